#pragma once

// Only with DRAWERBENCH_WITH_ROS (the target defines it to 1 when ROS 1 was found). Kept to
// C++17 and free of ROS headers, so any DrawerBench code can include it.

#include <filesystem>
#include <memory>
#include <string>

#include "core/camera/camera_source.hpp"

namespace drawerbench::camera {

struct BagOptions {
  // Empty topics: /camera/color/image_raw, /camera/aligned_depth_to_color/image_raw and
  // /camera/color/camera_info when the bag has the colour topic, else the RealSense recording
  // layout (/device_0/sensor_N/Color_0/image/data, .../Depth_0/image/data, their
  // info/camera_info and option/Depth_Units/value).
  std::string color_topic, depth_topic, info_topic;
  double tolerance_s = 0.02;             // the largest colour/depth stamp difference of a pair
  double depth_scale_m = 0.001;          // 16UC1 / mono16 units (REP 118: millimetres); a
                                         // RealSense recording's Depth_Units replaces it
  double float_depth_scale_m = 0.00025;  // what 32FC1 metres are stored as
};

// A ROS 1 bag (rosbag_storage): colour and depth sensor_msgs/Image (rgb8/bgr8; 16UC1, mono16 or
// 32FC1) paired by header stamp (approximate synchronisation within tolerance_s) and the first
// sensor_msgs/CameraInfo. open() reads every image's header once to pair them; next() reads
// one pair.
class BagSource : public CameraSource {
 public:
  explicit BagSource(std::filesystem::path bag, BagOptions options = {});
  ~BagSource() override;
  std::string name() const override;
  std::string kind() const override { return "rosbag"; }
  void open() override;
  std::optional<std::size_t> frames() const override;
  std::optional<CameraFrame> next() override;

  // After open(): the topics in use (the layout found when none were given).
  const BagOptions& resolved() const;

 private:
  struct Impl;
  std::filesystem::path path_;
  BagOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drawerbench::camera
