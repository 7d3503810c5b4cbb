// ROS 1 bags: written here with rosbag_storage (the default realsense2_camera topics and the
// RealSense SDK's recording layout), imported, recorded as demonstrations, and every broken
// bag the source names: wrong encodings, missing camera_info, unsynchronised streams, sizes,
// truncated and non-bag files.
#include <geometry_msgs/Transform.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float32.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "core/camera/bag_source.hpp"
#include "core/camera/ros_conversion.hpp"
#include "core/common/input_error.hpp"
#include "core/recording/demonstration.hpp"
#include "tests/unit/camera/camera_test_support.hpp"

namespace drawerbench::camera {
namespace {

using test::contains;
using test::fresh_dir;
using test::input_error;
using test::pattern_depth;
using test::pattern_rgb;
namespace fs = std::filesystem;

constexpr int kW = 8, kH = 6;
const std::string kColor = "/camera/color/image_raw";
const std::string kDepth = "/camera/aligned_depth_to_color/image_raw";
const std::string kInfo = "/camera/color/camera_info";

sensor_msgs::Image color_image(int k, double stamp, const std::string& encoding = "rgb8",
                               int width = kW) {
  sensor_msgs::Image m;
  m.header.stamp = ros::Time(stamp);
  m.width = static_cast<std::uint32_t>(width);
  m.height = kH;
  m.encoding = encoding;
  const auto rgb = pattern_rgb(width, kH, k);
  if (encoding == "mono8") {
    m.step = static_cast<std::uint32_t>(width);
    m.data.assign(static_cast<std::size_t>(width * kH), 1);
    return m;
  }
  m.step = static_cast<std::uint32_t>(3 * width);
  m.data = rgb;
  if (encoding == "bgr8") {
    for (std::size_t i = 0; i < m.data.size(); i += 3) std::swap(m.data[i], m.data[i + 2]);
  }
  return m;
}

sensor_msgs::Image depth_image(int k, double stamp, const std::string& encoding = "16UC1") {
  sensor_msgs::Image m;
  m.header.stamp = ros::Time(stamp);
  m.width = kW;
  m.height = kH;
  m.encoding = encoding;
  const auto depth = pattern_depth(kW, kH, k);
  if (encoding == "32FC1") {
    // Metres at 1 mm units, plus one NaN (no return) and one beyond 16 bits.
    m.step = 4 * kW;
    m.data.resize(4 * depth.size());
    for (std::size_t i = 0; i < depth.size(); ++i) {
      float v = static_cast<float>(depth[i] * 0.001);
      if (i == 0) v = std::numeric_limits<float>::quiet_NaN();
      if (i == 1) v = 100.0F;
      std::memcpy(&m.data[4 * i], &v, 4);
    }
    return m;
  }
  m.step = 2 * kW;
  m.data.resize(2 * depth.size());
  std::memcpy(m.data.data(), depth.data(), m.data.size());
  return m;
}

sensor_msgs::CameraInfo camera_info(double stamp) {
  sensor_msgs::CameraInfo m;
  m.header.stamp = ros::Time(stamp);
  m.width = kW;
  m.height = kH;
  m.K = {5.0, 0, 3.5, 0, 5.5, 2.5, 0, 0, 1};
  return m;
}

struct BagSpec {
  std::string color_encoding = "rgb8";
  std::string depth_encoding = "16UC1";
  double depth_offset_s = 0.004;
  bool info = true;
  int color_width = kW;
  int frames = 5;
};

// Colour at 100 + k / 15 s, depth depth_offset_s later (written in arrival order, the way
// rosbag record stores them), plus a colour image with no depth near it at the end.
fs::path write_bag(const std::string& name, const BagSpec& spec = {}) {
  const fs::path path = fresh_dir(name) / "camera.bag";
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  const double t0 = 100.0;
  if (spec.info) bag.write(kInfo, ros::Time(t0), camera_info(t0));
  for (int k = 0; k < spec.frames; ++k) {
    const double t = t0 + k / 15.0;
    bag.write(kColor, ros::Time(t + 0.001),
              color_image(k, t, spec.color_encoding, spec.color_width));
    bag.write(kDepth, ros::Time(t + spec.depth_offset_s + 0.001),
              depth_image(k, t + spec.depth_offset_s, spec.depth_encoding));
  }
  const double late = t0 + spec.frames / 15.0 + 1.0;
  bag.write(kColor, ros::Time(late), color_image(99, late, spec.color_encoding, spec.color_width));
  bag.close();
  return path;
}

TEST(CameraBagSource, ImportsTheDefaultTopics) {
  const fs::path path = write_bag("default");
  BagSource source(path);
  EXPECT_EQ(source.kind(), "rosbag");
  source.open();
  EXPECT_EQ(source.resolved().color_topic, kColor);
  EXPECT_EQ(source.resolved().depth_topic, kDepth);
  ASSERT_EQ(source.frames(), std::optional<std::size_t>(5));  // the late colour has no depth
  for (int k = 0; k < 5; ++k) {
    const auto f = source.next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->image.rgb, pattern_rgb(kW, kH, k)) << k;
    EXPECT_EQ(f->image.depth, pattern_depth(kW, kH, k)) << k;
    EXPECT_NEAR(f->timestamp_s, 100.0 + k / 15.0, 1e-6);  // the colour's header stamp
    EXPECT_DOUBLE_EQ(f->depth_scale_m, 0.001);
    EXPECT_TRUE(f->depth_aligned_to_color);
    EXPECT_DOUBLE_EQ(f->intrinsics.fx, 5.0);
    EXPECT_DOUBLE_EQ(f->intrinsics.fy, 5.5);
    EXPECT_DOUBLE_EQ(f->intrinsics.cx, 3.5);
    EXPECT_DOUBLE_EQ(f->intrinsics.cy, 2.5);
  }
  EXPECT_FALSE(source.next());
}

TEST(CameraBagSource, RecordsADemonstration) {
  BagSpec spec;
  spec.color_encoding = "bgr8";
  const fs::path path = write_bag("record", spec);
  BagSource source(path);
  RecordOptions options;
  options.capture_pose = [](const CameraFrame& f) {
    CapturePose p;
    p.tcp_pose = {0.5, 0.0, 0.4, 0.0, 3.14, f.timestamp_s - 100.0};
    return p;
  };
  const fs::path out = fresh_dir("record_out") / "demo";
  EXPECT_EQ(record_demonstration(source, out, options).frames, 5U);
  const auto meta = recording::read_demonstration_meta(out);
  EXPECT_EQ(meta.source, "rosbag");
  EXPECT_DOUBLE_EQ(meta.depth_scale_m, 0.001);
  EXPECT_NEAR(meta.frames[3].tcp_pose[5], 3 / 15.0, 1e-6);
  const auto f = recording::read_frame(out, meta, 2);
  EXPECT_EQ(f.rgb, pattern_rgb(kW, kH, 2));  // bgr8 turned into RGB
  EXPECT_EQ(f.depth, pattern_depth(kW, kH, 2));
}

TEST(CameraBagSource, FloatDepthInMetres) {
  BagSpec spec;
  spec.depth_encoding = "32FC1";
  BagSource source(write_bag("float", spec));
  const auto f = source.next();
  ASSERT_TRUE(f);
  EXPECT_DOUBLE_EQ(f->depth_scale_m, 0.00025);
  EXPECT_EQ(f->image.depth[0], 0);         // NaN: no depth
  EXPECT_EQ(f->image.depth[1], 0);         // 100 m does not fit 16 bits at 0.25 mm
  EXPECT_EQ(f->image.depth[5], 4 * 1005);  // 1.005 m
}

// The RealSense SDK layout's streams, and what every such recording starts with: the depth
// sensor's Depth_Units (0.25 mm) and the depth stream's camera_info.
const std::string kRsDepth = "/device_0/sensor_0/Depth_0";
const std::string kRsColor = "/device_0/sensor_1/Color_0";

void write_realsense_header(rosbag::Bag& bag) {
  std_msgs::Float32 units;
  units.data = 0.00025F;
  bag.write("/device_0/sensor_0/option/Depth_Units/value", ros::Time(50), units);
  bag.write(kRsDepth + "/info/camera_info", ros::Time(50), camera_info(50));
}

TEST(CameraBagSource, ImportsTheRealSenseRecordingLayout) {
  const fs::path path = fresh_dir("realsense") / "d435.bag";
  {
    rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
    const std::string &depth = kRsDepth, &color = kRsColor;
    write_realsense_header(bag);
    auto color_info = camera_info(50);
    color_info.K[0] = 9.0;
    bag.write(color + "/info/camera_info", ros::Time(50), color_info);
    for (int k = 0; k < 3; ++k) {
      const double t = 50.0 + k / 30.0;
      bag.write(color + "/image/data", ros::Time(t), color_image(k, t));
      bag.write(depth + "/image/data", ros::Time(t + 0.002), depth_image(k, t + 0.002, "mono16"));
    }
  }
  BagSource source(path);
  source.open();
  EXPECT_EQ(source.resolved().color_topic, "/device_0/sensor_1/Color_0/image/data");
  EXPECT_EQ(source.resolved().depth_topic, "/device_0/sensor_0/Depth_0/image/data");
  EXPECT_EQ(source.resolved().info_topic, "/device_0/sensor_0/Depth_0/info/camera_info");
  ASSERT_EQ(source.frames(), std::optional<std::size_t>(3));
  const auto f = source.next();
  ASSERT_TRUE(f);
  EXPECT_DOUBLE_EQ(f->depth_scale_m, 0.00025F);  // the recording's Depth_Units
  EXPECT_FALSE(f->depth_aligned_to_color);       // the SDK records depth in its own frame
  EXPECT_DOUBLE_EQ(f->intrinsics.fx, 5.0);       // ... so the depth stream's intrinsics
  EXPECT_EQ(f->image.depth, pattern_depth(kW, kH, 0));
}

TEST(CameraBagSource, RegistersRealSenseDepthIntoAColourImageOfAnotherSize) {
  // An L515-like recording: depth 8x6 in its own camera, colour 16x12 from a camera 10 cm
  // beside and 5 cm behind it; each stream's extrinsics from the reference (the depth stream)
  // on <stream>/tf/0, as the SDK writes them. Depth: a plane 1 m away.
  const fs::path path = fresh_dir("realsense_sizes") / "l515.bag";
  {
    rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
    const std::string &depth = kRsDepth, &color = kRsColor;
    write_realsense_header(bag);
    sensor_msgs::CameraInfo color_info = camera_info(50);
    color_info.width = 2 * kW;
    color_info.height = 2 * kH;
    color_info.K = {10.0, 0, 7.5, 0, 10.0, 5.5, 0, 0, 1};
    bag.write(color + "/info/camera_info", ros::Time(50), color_info);
    geometry_msgs::Transform identity, beside;
    identity.rotation.w = 1.0;
    beside.rotation.w = 1.0;
    beside.translation.x = 0.1;
    beside.translation.z = 0.05;
    bag.write(depth + "/tf/0", ros::Time(50), identity);
    bag.write(color + "/tf/0", ros::Time(50), beside);
    for (int k = 0; k < 2; ++k) {
      const double t = 50.0 + k / 30.0;
      sensor_msgs::Image c;
      c.header.stamp = ros::Time(t);
      c.width = 2 * kW;
      c.height = 2 * kH;
      c.encoding = "rgb8";
      c.step = 3 * c.width;
      c.data.assign(static_cast<std::size_t>(c.step) * c.height, 77);
      bag.write(color + "/image/data", ros::Time(t), c);
      sensor_msgs::Image d = depth_image(k, t + 0.002, "mono16");
      const std::uint16_t plane = 4000;
      for (std::size_t i = 0; i < d.data.size(); i += 2) std::memcpy(&d.data[i], &plane, 2);
      bag.write(depth + "/image/data", ros::Time(t + 0.002), d);
    }
  }
  BagSource source(path);
  source.open();
  const auto f = source.next();
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->depth_aligned_to_color);
  EXPECT_EQ(f->image.width, 2 * kW);
  EXPECT_EQ(f->image.height, 2 * kH);
  EXPECT_DOUBLE_EQ(f->intrinsics.fx, 10.0);  // the colour camera's
  ASSERT_EQ(f->image.depth.size(), static_cast<std::size_t>(4 * kW * kH));
  // The centre of the colour image sees the plane at 1.05 m; its left column looks past the
  // depth camera's left edge (pixel -0.94 there): no depth.
  EXPECT_EQ(f->image.depth[static_cast<std::size_t>(6 * 2 * kW + 8)], 4200);
  EXPECT_EQ(f->image.depth[static_cast<std::size_t>(6 * 2 * kW + 0)], 0);
  EXPECT_EQ(f->image.rgb[0], 77);
}

TEST(CameraBagSource, WrongColourEncoding) {
  BagSpec spec;
  spec.color_encoding = "mono8";
  const fs::path path = write_bag("mono8", spec);
  BagSource source(path);
  const std::string e = input_error([&] { source.open(); });
  EXPECT_TRUE(contains(e, path.string() + ": field '" + kColor + ".encoding'")) << e;
  EXPECT_TRUE(contains(e, "rgb8 or bgr8, this stream is 'mono8'")) << e;
}

TEST(CameraBagSource, WrongDepthEncoding) {
  BagSpec spec;
  spec.depth_encoding = "rgb8";
  BagSource source(write_bag("depth_rgb8", spec));
  const std::string e = input_error([&] { source.open(); });
  EXPECT_TRUE(contains(e, kDepth + ".encoding")) << e;
  EXPECT_TRUE(contains(e, "16UC1, mono16")) << e;
}

TEST(CameraBagSource, MissingCameraInfo) {
  BagSpec spec;
  spec.info = false;
  const fs::path path = write_bag("no_info", spec);
  BagSource source(path);
  const std::string e = input_error([&] { source.open(); });
  EXPECT_TRUE(contains(e, "field '" + kInfo + "': the bag has no camera_info")) << e;
  EXPECT_TRUE(contains(e, kColor + " (sensor_msgs/Image)")) << e;  // what the bag holds
}

TEST(CameraBagSource, UnsynchronisedStreams) {
  BagSpec spec;
  spec.depth_offset_s = 0.033;  // half a frame: never within 20 ms
  BagSource source(write_bag("unsync", spec));
  const std::string e = input_error([&] { source.open(); });
  EXPECT_TRUE(contains(e, "colour and depth are not synchronised")) << e;
  EXPECT_TRUE(contains(e, "0.033")) << e;
  // A wider tolerance pairs them.
  BagOptions wide;
  wide.tolerance_s = 0.04;
  BagSource again(write_bag("unsync_wide", spec), wide);
  again.open();
  EXPECT_EQ(again.frames(), std::optional<std::size_t>(5));
}

TEST(CameraBagSource, ColourAndDepthOfDifferentSizes) {
  BagSpec spec;
  spec.color_width = kW + 2;
  BagSource source(write_bag("sizes", spec));
  const std::string e = input_error([&] { source.next(); });
  EXPECT_TRUE(contains(e, "depth is 8x6 but colour (" + kColor + ") is 10x6")) << e;
}

// image_transport's compressed colour (PNG here, so the test can compare exactly) and
// compressedDepth (16UC1: a 12-byte header, then a 16-bit PNG).
sensor_msgs::CompressedImage compressed_color(int k, double stamp) {
  const auto rgb = pattern_rgb(kW, kH, k);
  cv::Mat bgr(kH, kW, CV_8UC3);
  for (int i = 0; i < kW * kH; ++i) {
    bgr.data[3 * i + 0] = rgb[3 * i + 2];
    bgr.data[3 * i + 1] = rgb[3 * i + 1];
    bgr.data[3 * i + 2] = rgb[3 * i + 0];
  }
  sensor_msgs::CompressedImage m;
  m.header.stamp = ros::Time(stamp);
  m.format = "rgb8; png compressed bgr8";
  cv::imencode(".png", bgr, m.data);
  return m;
}

sensor_msgs::CompressedImage compressed_depth(int k, double stamp) {
  auto depth = pattern_depth(kW, kH, k);
  const cv::Mat d(kH, kW, CV_16UC1, depth.data());
  std::vector<std::uint8_t> png;
  cv::imencode(".png", d, png);
  sensor_msgs::CompressedImage m;
  m.header.stamp = ros::Time(stamp);
  m.format = "16UC1; compressedDepth png";
  m.data.assign(12, 0);  // ConfigHeader: format (PNG) and two unused quantisation parameters
  m.data[0] = 1;
  m.data.insert(m.data.end(), png.begin(), png.end());
  return m;
}

TEST(CameraBagSource, ReadsCompressedColourAndDepth) {
  const fs::path path = fresh_dir("compressed") / "c.bag";
  const std::string color_topic = kColor + "/compressed", depth_topic = kDepth + "/compressedDepth";
  {
    rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
    bag.write(kInfo, ros::Time(1), camera_info(1));
    for (int k = 0; k < 3; ++k) {
      const double t = 1.0 + k / 15.0;
      bag.write(color_topic, ros::Time(t), compressed_color(k, t));
      bag.write(depth_topic, ros::Time(t + 0.003), compressed_depth(k, t + 0.003));
    }
  }
  BagOptions o;
  o.color_topic = color_topic;
  o.depth_topic = depth_topic;
  BagSource source(path, o);
  source.open();
  ASSERT_EQ(source.frames(), std::optional<std::size_t>(3));
  for (int k = 0; k < 3; ++k) {
    const auto f = source.next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->image.rgb, pattern_rgb(kW, kH, k)) << "frame " << k;
    EXPECT_EQ(f->image.depth, pattern_depth(kW, kH, k)) << "frame " << k;
  }
}

TEST(CameraBagSource, ReadsCompressedFloatDepthAsInverseDepth) {
  // 32FC1 compressedDepth: v = a / depth + b in 16 bits (a = q (q + 1), b = 1 - a / max depth,
  // q = 100, max 10 m); 0 = no depth.
  const float a = 100.0F * 101.0F, b = 1.0F - a / 10.0F;
  std::vector<std::uint16_t> inverse(static_cast<std::size_t>(kW * kH));
  for (std::size_t i = 0; i < inverse.size(); ++i) {
    const float metres = 0.5F + 0.25F * static_cast<float>(i % 4);
    inverse[i] = static_cast<std::uint16_t>(std::lround(a / metres + b));
  }
  inverse[0] = 0;
  const cv::Mat d(kH, kW, CV_16UC1, inverse.data());
  std::vector<std::uint8_t> png;
  cv::imencode(".png", d, png);
  sensor_msgs::CompressedImage m;
  m.format = "32FC1; compressedDepth png";
  m.data.assign(12, 0);
  std::memcpy(m.data.data() + 4, &a, 4);
  std::memcpy(m.data.data() + 8, &b, 4);
  m.data.insert(m.data.end(), png.begin(), png.end());
  const sensor_msgs::Image out = ros_detail::decompress(m, true, "bag", "/depth");
  ASSERT_EQ(out.encoding, "32FC1");
  ASSERT_EQ(out.data.size(), 4u * kW * kH);
  for (std::size_t i = 0; i < inverse.size(); ++i) {
    float metres;
    std::memcpy(&metres, out.data.data() + 4 * i, 4);
    if (i == 0) {
      EXPECT_TRUE(std::isnan(metres));
    } else {
      EXPECT_NEAR(metres, 0.5F + 0.25F * static_cast<float>(i % 4), 0.001F) << i;
    }
  }
  // A depth stream that is not one.
  sensor_msgs::CompressedImage jpeg;
  jpeg.format = "jpeg";
  jpeg.data = {1, 2, 3};
  EXPECT_TRUE(contains(input_error([&] { ros_detail::decompress(jpeg, true, "bag", "/d"); }),
                       "is not a depth stream"));
}

TEST(CameraBagSource, CompressedImagesThatDoNotDecodeAreNamed) {
  const fs::path path = fresh_dir("compressed_bad") / "c.bag";
  {
    rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
    bag.write(kInfo, ros::Time(1), camera_info(1));
    sensor_msgs::CompressedImage c;
    c.format = "jpeg";
    c.data = {1, 2, 3, 4};
    bag.write(kColor, ros::Time(1), c);
    bag.write(kDepth, ros::Time(1), depth_image(0, 1.0));
  }
  BagSource source(path);
  const std::string e = input_error([&] { source.open(); });
  EXPECT_TRUE(contains(e, "field '" + kColor +
                              ".format': compressed image (format 'jpeg') does "
                              "not decode"))
      << e;
}

TEST(CameraBagSource, TopicsNotInTheBag) {
  BagOptions options;
  options.color_topic = "/wrist/color/image_raw";
  BagSource source(write_bag("topics"), options);
  const std::string e = input_error([&] { source.open(); });
  EXPECT_TRUE(contains(e, "field '/wrist/color/image_raw': the bag has no colour images")) << e;
}

TEST(CameraBagSource, TruncatedBag) {
  const fs::path good = write_bag("truncated");
  const auto size = fs::file_size(good);
  for (const double fraction : {0.1, 0.5, 0.97}) {
    const fs::path cut = good.parent_path() / ("cut" + std::to_string(fraction) + ".bag");
    fs::copy_file(good, cut, fs::copy_options::overwrite_existing);
    fs::resize_file(cut, static_cast<std::uintmax_t>(static_cast<double>(size) * fraction));
    BagSource source(cut);
    const std::string e = input_error([&] {
      source.open();
      while (source.next()) {
      }
    });
    EXPECT_TRUE(contains(e, cut.string() + ": is truncated or corrupt")) << fraction << ": " << e;
    EXPECT_TRUE(contains(e, "rosbag reindex")) << e;
  }
}

TEST(CameraBagSource, NotABagAndNoFile) {
  const fs::path junk = fresh_dir("junk") / "notes.bag";
  std::ofstream(junk) << "not a bag\n";
  BagSource source(junk);
  const std::string e = input_error([&] { source.open(); });
  EXPECT_TRUE(contains(e, junk.string() + ": is truncated or corrupt")) << e;
  BagSource missing(fresh_dir("missing") / "none.bag");
  EXPECT_TRUE(contains(input_error([&] { missing.open(); }), "does not exist"));
}

}  // namespace
}  // namespace drawerbench::camera
