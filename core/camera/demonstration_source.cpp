#include "core/camera/demonstration_source.hpp"

namespace drawerbench::camera {

DemonstrationSource::DemonstrationSource(std::filesystem::path dir) : dir_(std::move(dir)) {}

std::string DemonstrationSource::name() const { return "demonstration " + dir_.string(); }

void DemonstrationSource::open() {
  if (meta_) return;
  meta_ = recording::read_demonstration_meta(dir_);
  next_ = 0;
}

std::optional<std::size_t> DemonstrationSource::frames() const {
  if (!meta_) return std::nullopt;
  return meta_->frames.size();
}

std::optional<CameraFrame> DemonstrationSource::next() {
  open();
  if (next_ >= static_cast<int>(meta_->frames.size())) return std::nullopt;
  const auto& info = meta_->frames[static_cast<std::size_t>(next_)];
  CameraFrame f;
  f.image = recording::read_frame(dir_, *meta_, next_);
  // Labels are the simulator's ground truth, not camera data: a re-recording leaves them out.
  f.image.labels.clear();
  f.intrinsics = meta_->intrinsics;
  f.depth_scale_m = meta_->depth_scale_m;
  f.depth_aligned_to_color = meta_->depth_aligned_to_color;
  f.timestamp_s = info.timestamp_s;
  f.tcp_pose = info.tcp_pose;
  f.joints = info.joints;
  ++next_;
  return f;
}

}  // namespace drawerbench::camera
