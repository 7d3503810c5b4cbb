#include <cmath>
#include <limits>
#include <string>

#include "core/common/input_error.hpp"
#include "core/vision/detector.hpp"

namespace drawerbench::vision {

namespace fs = std::filesystem;

std::string to_string(ArticulationClass c) {
  switch (c) {
    case ArticulationClass::kDrawer:
      return "drawer";
    case ArticulationClass::kDoor:
      return "door";
    case ArticulationClass::kUnknown:
      return "unknown";
  }
  return "unknown";
}

DepthSequence load_depth_sequence(const fs::path& demo_dir) {
  const recording::DemonstrationMeta meta = recording::read_demonstration_meta(demo_dir);
  const std::string meta_path = (demo_dir / "meta.json").string();
  if (meta.frames.size() < 5) {
    throw InputError(meta_path, "frames",
                     "the demonstration has " + std::to_string(meta.frames.size()) +
                         " frames; detection needs at least 5",
                     "record the whole opening (about 2-3 s at 10 fps)");
  }
  if (!(meta.depth_scale_m >= 1e-5 && meta.depth_scale_m <= 1e-2)) {
    throw InputError(
        meta_path, "depth_scale_m",
        "depth scale " + std::to_string(meta.depth_scale_m) + " m per unit is implausible",
        "use the camera's depth unit: 0.00025 for an L515, 0.001 for a D4xx or TUM "
        "(1/5000 = 0.0002)");
  }
  const auto& in = meta.intrinsics;
  if (!(in.fx > 0 && in.fy > 0 && std::isfinite(in.cx) && std::isfinite(in.cy))) {
    throw InputError(meta_path, "intrinsics", "focal lengths must be positive and finite",
                     "take fx, fy, cx, cy from the camera's calibration");
  }
  DepthSequence seq;
  seq.intrinsics = in;
  const std::size_t n = static_cast<std::size_t>(in.width) * static_cast<std::size_t>(in.height);
  const float scale = static_cast<float>(meta.depth_scale_m);
  // A frame without depth (the arm over the lens) is kept as it is; a recording without any
  // depth is refused.
  bool any_depth = false;
  for (std::size_t k = 0; k < meta.frames.size(); ++k) {
    const auto& info = meta.frames[k];
    for (std::size_t i = 0; i < 6; ++i) {
      if (!std::isfinite(info.tcp_pose[i])) {
        throw InputError(meta_path,
                         "frames[" + std::to_string(k) + "].tcp_pose[" + std::to_string(i) + "]",
                         "the capture pose is not a finite number",
                         "record the robot's actual_TCP_pose with every frame");
      }
    }
    const std::vector<std::uint16_t> raw =
        recording::read_depth(demo_dir, meta, static_cast<int>(k));
    std::vector<float> depth(n);
    std::size_t valid = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (raw[i] == 0) {
        depth[i] = std::numeric_limits<float>::quiet_NaN();
      } else {
        depth[i] = static_cast<float>(raw[i]) * scale;
        ++valid;
      }
    }
    any_depth = any_depth || valid > 0;
    seq.depth_m.push_back(std::move(depth));
    seq.tcp_poses.push_back(info.tcp_pose);
    seq.timestamps_s.push_back(info.timestamp_s);
  }
  if (meta.depth_aligned_to_color) {
    seq.read_grey = [demo_dir, meta](int k) { return recording::read_grey(demo_dir, meta, k); };
  }
  if (!any_depth) {
    throw InputError((demo_dir / meta.frames.front().depth).parent_path().string(), "",
                     "no depth image of the recording has a valid pixel (all zero)",
                     "check the camera's depth stream and that depth is aligned to colour");
  }
  return seq;
}

}  // namespace drawerbench::vision
