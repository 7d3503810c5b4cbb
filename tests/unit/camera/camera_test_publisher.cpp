// The camera side of the live ROS test: a separate ROS node (its own process, as a camera
// driver is) publishing colour, aligned depth and camera_info like realsense2_camera.
//   camera_test_publisher NAMESPACE MODE
// MODE: good (depth stamped 3 ms after colour), offset (depth 33 ms after, half a frame: never
// within 20 ms), mono8 (a colour encoding the source refuses), noinfo (no camera_info). Frame k (j
// = k % 600): colour red = j % 256, green 10 x, blue 20 y; depth 16UC1 = 1000 + 100 j + pixel index
// (the test checks that each pair is one frame). Publishes at 15 Hz for at most 60 s.
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <cstring>
#include <string>

int main(int argc, char** argv) {
  ros::init(argc, argv, "camera_test_publisher",
            ros::init_options::AnonymousName | ros::init_options::NoRosout);
  if (argc != 3) {
    std::fprintf(stderr, "usage: camera_test_publisher NAMESPACE MODE\n");
    return 2;
  }
  const std::string ns = argv[1];
  const std::string mode = argv[2];
  constexpr int kW = 8, kH = 6;
  ros::NodeHandle node;
  ros::Publisher color = node.advertise<sensor_msgs::Image>(ns + "/camera/color/image_raw", 5);
  ros::Publisher depth =
      node.advertise<sensor_msgs::Image>(ns + "/camera/aligned_depth_to_color/image_raw", 5);
  ros::Publisher info =
      node.advertise<sensor_msgs::CameraInfo>(ns + "/camera/color/camera_info", 1, true);
  sensor_msgs::CameraInfo ci;
  ci.header.frame_id = "camera_color_optical_frame";
  ci.width = kW;
  ci.height = kH;
  ci.K = {5.0, 0, 3.5, 0, 5.5, 2.5, 0, 0, 1};
  if (mode != "noinfo") info.publish(ci);

  ros::Rate rate(15);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(60);
  for (int k = 0; ros::ok() && ros::WallTime::now() < end; ++k) {
    const int j = k % 600;  // 1000 + 100 j stays within 16 bits
    const ros::Time stamp = ros::Time::now();
    sensor_msgs::Image c;
    c.header.stamp = stamp;
    c.header.frame_id = "camera_color_optical_frame";
    c.width = kW;
    c.height = kH;
    if (mode == "mono8") {
      c.encoding = "mono8";
      c.step = kW;
      c.data.assign(kW * kH, static_cast<std::uint8_t>(k));
    } else {
      c.encoding = "rgb8";
      c.step = 3 * kW;
      for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) {
          c.data.push_back(static_cast<std::uint8_t>(j % 256));
          c.data.push_back(static_cast<std::uint8_t>(10 * x));
          c.data.push_back(static_cast<std::uint8_t>(20 * y));
        }
      }
    }
    sensor_msgs::Image d;
    d.header.stamp = stamp + ros::Duration(mode == "offset" ? 0.033 : 0.003);
    d.header.frame_id = c.header.frame_id;
    d.width = kW;
    d.height = kH;
    d.encoding = "16UC1";
    d.step = 2 * kW;
    d.data.resize(2 * kW * kH);
    for (int i = 0; i < kW * kH; ++i) {
      const auto v = static_cast<std::uint16_t>(1000 + 100 * j + i);
      std::memcpy(&d.data[2 * i], &v, 2);
    }
    // Depth first on odd frames: arrival order must not matter.
    if (k % 2 == 1) depth.publish(d);
    color.publish(c);
    if (k % 2 == 0) depth.publish(d);
    ros::spinOnce();
    rate.sleep();
  }
  return 0;
}
