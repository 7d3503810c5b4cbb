#include "core/vision/ply_export.hpp"

#include <cmath>
#include <cstring>
#include <fstream>

#include "core/common/input_error.hpp"

namespace drawerbench::vision {

namespace fs = std::filesystem;

int export_ply(const fs::path& demo_dir, const fs::path& out_dir, const DetectionResult* model) {
  if (fs::exists(out_dir) && !fs::is_empty(out_dir)) {
    throw InputError(out_dir.string(), "", "the directory is not empty",
                     "give a new directory for the PLY files");
  }
  fs::create_directories(out_dir);
  const recording::DemonstrationMeta meta = recording::read_demonstration_meta(demo_dir);
  const auto& in = meta.intrinsics;
  // The model's front outline (first state) as 4 corners and 4 edges.
  std::vector<Eigen::Vector3d> corners;
  if (model != nullptr && model->cls != ArticulationClass::kUnknown) {
    const Eigen::Vector3d c = model->T_C_A.block<3, 1>(0, 3);
    const Eigen::Vector3d y = model->T_C_A.block<3, 1>(0, 1) * 0.5 * model->width_m;
    const Eigen::Vector3d z = model->T_C_A.block<3, 1>(0, 2) * 0.5 * model->height_m;
    corners = {c - y - z, c + y - z, c + y + z, c - y + z};
  }
  int written = 0;
  for (int k = 0; k < static_cast<int>(meta.frames.size()); ++k) {
    const recording::Frame f = recording::read_frame(demo_dir, meta, k);
    std::vector<float> xyz;
    std::vector<std::uint8_t> rgb;
    for (int v = 0; v < f.height; ++v) {
      for (int u = 0; u < f.width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * f.width + u;
        if (f.depth[i] == 0) continue;
        const double zm = f.depth[i] * meta.depth_scale_m;
        xyz.push_back(static_cast<float>((u - in.cx) / in.fx * zm));
        xyz.push_back(static_cast<float>((v - in.cy) / in.fy * zm));
        xyz.push_back(static_cast<float>(zm));
        rgb.insert(rgb.end(), f.rgb.begin() + static_cast<std::ptrdiff_t>(3 * i),
                   f.rgb.begin() + static_cast<std::ptrdiff_t>(3 * i + 3));
      }
    }
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.ply", k);
    const fs::path path = out_dir / name;
    std::ofstream out(path, std::ios::binary);
    if (!out) {
      throw InputError(path.string(), "", "cannot be created", "check the directory's permissions");
    }
    const std::size_t n = xyz.size() / 3;
    out << "ply\nformat binary_little_endian 1.0\ncomment DrawerBench frame " << k
        << " (camera optical frame, metres)\nelement vertex " << n + corners.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
           "property uchar green\nproperty uchar blue\n";
    if (!corners.empty()) out << "element edge 4\nproperty int vertex1\nproperty int vertex2\n";
    out << "end_header\n";
    for (std::size_t i = 0; i < n; ++i) {
      out.write(reinterpret_cast<const char*>(&xyz[3 * i]), 12);
      out.write(reinterpret_cast<const char*>(&rgb[3 * i]), 3);
    }
    for (const auto& c : corners) {
      const float p[3] = {static_cast<float>(c.x()), static_cast<float>(c.y()),
                          static_cast<float>(c.z())};
      const std::uint8_t red[3] = {255, 0, 0};
      out.write(reinterpret_cast<const char*>(p), 12);
      out.write(reinterpret_cast<const char*>(red), 3);
    }
    if (!corners.empty()) {
      for (int e = 0; e < 4; ++e) {
        const std::int32_t ab[2] = {static_cast<std::int32_t>(n + e),
                                    static_cast<std::int32_t>(n + (e + 1) % 4)};
        out.write(reinterpret_cast<const char*>(ab), 8);
      }
    }
    if (!out) throw InputError(path.string(), "", "writing failed", "check the free disk space");
    ++written;
  }
  return written;
}

}  // namespace drawerbench::vision
