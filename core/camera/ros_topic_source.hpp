#pragma once

// Only with DRAWERBENCH_WITH_ROS (the target defines it to 1 when ROS 1 was found). Kept to
// C++17 and free of ROS headers, so any DrawerBench code can include it.

#include <memory>
#include <string>

#include "core/camera/camera_source.hpp"

namespace drawerbench::camera {

struct RosTopicOptions {
  std::string color_topic = "/camera/color/image_raw";
  std::string depth_topic = "/camera/aligned_depth_to_color/image_raw";
  std::string info_topic = "/camera/color/camera_info";
  double tolerance_s = 0.02;             // the largest colour/depth stamp difference of a pair
  double timeout_s = 10.0;               // for the master, the first camera_info and each pair
  double depth_scale_m = 0.001;          // 16UC1 / mono16 units (REP 118: millimetres)
  double float_depth_scale_m = 0.00025;  // what 32FC1 metres are stored as
  // The master's URI; empty: ROS_MASTER_URI. roscpp is one node per process, initialised once:
  // every RosTopicSource of a process must use the same master.
  std::string master_uri;
  std::string node_name = "drawerbench_camera";  // made unique by roscpp (anonymous name)
  int queue_size = 10;  // images kept per stream while waiting for their partner
};

// Live ROS 1 topics through roscpp: colour and depth sensor_msgs/Image paired by header stamp
// (approximate synchronisation: the closest depth within tolerance_s of a colour image, once a
// later depth shows no closer one is coming) and the latest sensor_msgs/CameraInfo. Callbacks
// run on a private spinner thread and only queue messages; next() pairs and converts them on
// the caller's thread.
class RosTopicSource : public CameraSource {
 public:
  explicit RosTopicSource(RosTopicOptions options = {});
  ~RosTopicSource() override;
  std::string name() const override;
  std::string kind() const override { return "ros"; }
  // Connects to the master, subscribes and waits for camera_info (InputError after timeout_s
  // naming the master or the topic).
  void open() override;
  std::optional<std::size_t> frames() const override { return std::nullopt; }
  // Waits up to timeout_s for the next synchronised pair.
  std::optional<CameraFrame> next() override;

 private:
  struct Impl;
  RosTopicOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drawerbench::camera
