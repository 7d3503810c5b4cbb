#pragma once

// Internal to core/camera's ROS sources (C++17, ROS 1 headers): sensor_msgs to CameraFrame.

#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include <string>

#include "core/camera/camera_source.hpp"
#include "core/camera/registration.hpp"

namespace drawerbench::camera::ros_detail {

// How depth images become our 16-bit depth.
struct DepthUnits {
  double depth_scale_m = 0.001;          // 16UC1 / mono16: metres per unit (REP 118: mm)
  double float_depth_scale_m = 0.00025;  // 32FC1 (metres) is stored at this scale
};

// The header's stamp in seconds, or `fallback_s` (the bag's receive time) when it is zero.
double stamp_s(const std_msgs::Header& header, double fallback_s);

// InputError (source, "<topic>.encoding") for an encoding we do not read: colour rgb8/bgr8,
// depth 16UC1/mono16/32FC1.
void check_color_encoding(const sensor_msgs::Image& image, const std::string& source,
                          const std::string& topic);
void check_depth_encoding(const sensor_msgs::Image& image, const std::string& source,
                          const std::string& topic);

recording::CameraIntrinsics intrinsics_from(const sensor_msgs::CameraInfo& info,
                                            const std::string& source, const std::string& topic);

// One frame from a synchronised colour/depth pair: sizes, row strides and data lengths checked
// (InputError naming the topic), bgr8 turned into RGB, 32FC1 metres quantised, big-endian
// data swapped.
CameraFrame make_frame(const sensor_msgs::Image& color, const sensor_msgs::Image& depth,
                       const recording::CameraIntrinsics& intrinsics, const DepthUnits& units,
                       const std::string& source, const std::string& color_topic,
                       const std::string& depth_topic);

// A sensor_msgs/CompressedImage decoded (OpenCV) into the sensor_msgs/Image it was made from:
// colour "jpeg"/"png" (image_transport's compressed: bgr8), depth "compressedDepth" (16UC1 as
// 16-bit PNG behind its 12-byte header; 32FC1 as quantised inverse depth, back to metres) or a
// 16-bit PNG. InputError (source, topic) for a format or payload that does not decode.
sensor_msgs::Image decompress(const sensor_msgs::CompressedImage& image, bool depth,
                              const std::string& source, const std::string& topic);

// Depth recorded in its own camera's frame, registered into the colour camera's.
struct Registration {
  recording::CameraIntrinsics depth, color;
  RigidTransform color_from_depth;
  std::string color_info_topic;
};

// The same frame with the depth registered into the colour image (register_depth): the colour
// image's size and intrinsics; each image checked against its own stream's camera_info.
CameraFrame make_registered_frame(const sensor_msgs::Image& color, const sensor_msgs::Image& depth,
                                  const Registration& registration, const DepthUnits& units,
                                  const std::string& source, const std::string& color_topic,
                                  const std::string& depth_topic);

}  // namespace drawerbench::camera::ros_detail
