#pragma once
// One place that turns "what the operator picked" into a camera source: the drawerbench GUI's
// source picker and `drawerctl import` both use it.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/camera/camera_source.hpp"

namespace drawerbench::camera {

struct SourceSpec {
  // "demonstration" (path: its folder), "tum" (path: the sequence's folder), "rosbag" (path: the
  // .bag file) or "ros" (live topics; no path).
  std::string kind;
  std::filesystem::path path;
  double tolerance_s = 0.02;  // colour/depth pairing (TUM, bags, topics)
  // TUM: the associations file, an intrinsics JSON file or a TUM camera name (fr1, fr2, fr3, ros).
  std::filesystem::path associations, intrinsics_file;
  std::string camera;
  // Bags and live topics: empty takes the defaults (the thesis's RealSense topics; for bags
  // also the RealSense recording layout).
  std::string color_topic, depth_topic, info_topic;
  double timeout_s = 10.0;  // live topics
};

// The kinds this build can open ("rosbag" and "ros" only with DRAWERBENCH_WITH_ROS).
std::vector<std::string> source_kinds();

// A new, unopened source. InputError naming `field` ("kind", "path") for an unknown kind, a kind
// this build lacks (with how to get it), or a missing path.
std::unique_ptr<CameraSource> make_source(const SourceSpec& spec,
                                          const std::string& field_prefix = "");

}  // namespace drawerbench::camera
