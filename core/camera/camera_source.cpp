#include "core/camera/camera_source.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>

#include "core/common/input_error.hpp"

namespace drawerbench::camera {

namespace {

void require_finite(const std::array<double, 6>& values, const char* what, std::size_t frame) {
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (!std::isfinite(values[k])) {
      throw std::invalid_argument("record_demonstration: frame " + std::to_string(frame) + "'s " +
                                  what + "[" + std::to_string(k) +
                                  "] is not finite (the capture pose must be a real pose)");
    }
  }
}

std::string size_text(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// A source whose frames change camera mid-way cannot be one demonstration: meta.json holds one
// set of intrinsics and one depth scale for every frame.
void check_same_camera(const std::string& source, const recording::DemonstrationMeta& meta,
                       const CameraFrame& f, std::size_t index) {
  const auto& k = meta.intrinsics;
  const auto& n = f.intrinsics;
  const std::string where = "frame " + std::to_string(index);
  if (n.width != k.width || n.height != k.height) {
    throw InputError(source, where,
                     "the image is " + size_text(n.width, n.height) +
                         " but the recording started at " + size_text(k.width, k.height),
                     "record one stream configuration per demonstration");
  }
  if (n.fx != k.fx || n.fy != k.fy || n.cx != k.cx || n.cy != k.cy) {
    throw InputError(source, where, "the camera intrinsics changed during the recording",
                     "record one camera configuration per demonstration");
  }
  if (f.depth_scale_m != meta.depth_scale_m) {
    throw InputError(source, where,
                     "the depth scale changed from " + std::to_string(meta.depth_scale_m) + " to " +
                         std::to_string(f.depth_scale_m) + " m per unit",
                     "record one depth configuration per demonstration");
  }
}

}  // namespace

RecordResult record_demonstration(CameraSource& source, const std::filesystem::path& out,
                                  const RecordOptions& options) {
  source.open();
  const auto available = source.frames();
  if (!available && options.frames == 0) {
    throw std::invalid_argument("record_demonstration: " + source.name() +
                                " is live; say how many frames to record");
  }
  std::size_t wanted = options.frames;
  if (available && (wanted == 0 || wanted > *available)) wanted = *available;
  if (wanted == 0) {
    throw InputError(source.name(), "", "has no frames to record",
                     "check that the recording holds colour and depth images");
  }
  DemonstrationRecorder recorder(out, source.name(), source.kind(), options.scenario);
  while (recorder.frames() < wanted) {
    std::optional<CameraFrame> f = source.next();
    if (!f) break;
    recorder.add(*f, options.capture_pose ? options.capture_pose(*f) : pose_of(*f));
  }
  if (recorder.meta() == nullptr) {
    throw InputError(source.name(), "", "ended before its first frame",
                     "check that the recording holds colour and depth images");
  }
  return {recorder.frames(), *recorder.meta()};
}

CapturePose pose_of(const CameraFrame& frame) {
  CapturePose pose;
  if (frame.tcp_pose) pose.tcp_pose = *frame.tcp_pose;
  if (frame.joints) pose.joints = *frame.joints;
  return pose;
}

DemonstrationRecorder::DemonstrationRecorder(std::filesystem::path out, std::string source_name,
                                             std::string source_kind, std::string scenario)
    : out_(std::move(out)),
      name_(std::move(source_name)),
      kind_(std::move(source_kind)),
      scenario_(std::move(scenario)) {}

DemonstrationRecorder::~DemonstrationRecorder() = default;

const recording::DemonstrationMeta* DemonstrationRecorder::meta() const {
  return writer_ ? &writer_->meta() : nullptr;
}

void DemonstrationRecorder::add(const CameraFrame& f, const CapturePose& pose) {
  require_finite(pose.tcp_pose, "tcp_pose", frames_);
  require_finite(pose.joints, "joints", frames_);
  // The writer is created with the first frame: meta.json needs its intrinsics and depth scale.
  if (!writer_) {
    recording::DemonstrationMeta meta;
    meta.source = kind_;
    meta.scenario = scenario_;
    meta.intrinsics = f.intrinsics;
    meta.depth_scale_m = f.depth_scale_m;
    meta.depth_aligned_to_color = f.depth_aligned_to_color;
    writer_ = std::make_unique<recording::DemonstrationWriter>(out_, std::move(meta));
  } else {
    check_same_camera(name_, writer_->meta(), f, frames_);
  }
  writer_->add(f.image, f.timestamp_s, pose.tcp_pose, pose.joints);
  ++frames_;
}

}  // namespace drawerbench::camera
