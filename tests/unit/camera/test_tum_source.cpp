// TUM RGB-D import: a small sequence written here (PNGs and lists), its association by
// timestamp, recording it as a demonstration, and every bad input the importer names.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/camera/camera_source.hpp"
#include "core/camera/tum_source.hpp"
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

// TUM's cameras are VGA; the named intrinsics are for 640x480.
constexpr int kW = 640, kH = 480;

void write_color(const fs::path& path, int frame, int width = kW, int height = kH) {
  const auto rgb = pattern_rgb(width, height, frame);
  cv::Mat m(height, width, CV_8UC3);
  for (int i = 0; i < width * height; ++i) {  // PNGs through OpenCV are BGR
    m.data[3 * i + 0] = rgb[3 * i + 2];
    m.data[3 * i + 1] = rgb[3 * i + 1];
    m.data[3 * i + 2] = rgb[3 * i + 0];
  }
  ASSERT_TRUE(cv::imwrite(path.string(), m));
}

void write_depth(const fs::path& path, int frame, int width = kW, int height = kH) {
  auto depth = pattern_depth(width, height, frame);
  ASSERT_TRUE(cv::imwrite(path.string(), cv::Mat(height, width, CV_16UC1, depth.data())));
}

void write_text(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// A TUM-style sequence: colour at 1305031102.175304 + k / 30 s (k = 0..4), depth 7 ms later,
// except that colour 3 has no depth within 20 ms and there is one extra depth at the start.
fs::path write_sequence(const std::string& name) {
  const fs::path dir = fresh_dir(name) / "rgbd_dataset_freiburg1_drawer";
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "depth");
  std::string rgb_txt =
      "# color images\n# file: 'rgbd_dataset_freiburg1_drawer.bag'\n# timestamp filename\n";
  std::string depth_txt =
      "# depth maps\n# file: 'rgbd_dataset_freiburg1_drawer.bag'\n# timestamp filename\n";
  depth_txt += "1305031102.100000 depth/1305031102.100000.png\n";
  write_depth(dir / "depth/1305031102.100000.png", 90);
  for (int k = 0; k < 5; ++k) {
    char stamp[64], dstamp[64];
    std::snprintf(stamp, sizeof stamp, "%.6f", 1305031102.175304 + k / 30.0);
    std::snprintf(dstamp, sizeof dstamp, "%.6f",
                  1305031102.175304 + k / 30.0 + (k == 3 ? 0.025 : 0.007));
    rgb_txt += std::string(stamp) + " rgb/" + stamp + ".png\n";
    depth_txt += std::string(dstamp) + " depth/" + dstamp + ".png\n";
    write_color(dir / "rgb" / (std::string(stamp) + ".png"), k);
    write_depth(dir / "depth" / (std::string(dstamp) + ".png"), k);
  }
  write_text(dir / "rgb.txt", rgb_txt);
  write_text(dir / "depth.txt", depth_txt);
  return dir;
}

TEST(CameraTumSource, ImportsAnAssociatedSequence) {
  const fs::path dir = write_sequence("import");
  TumSource source(dir);
  source.open();
  ASSERT_EQ(source.frames(), std::optional<std::size_t>(4));  // colour 3 has no depth
  EXPECT_EQ(source.kind(), "tum");
  const std::vector<int> frames = {0, 1, 2, 4};
  for (int k : frames) {
    const auto f = source.next();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->image.width, kW);
    EXPECT_EQ(f->image.rgb, pattern_rgb(kW, kH, k)) << "frame " << k;
    EXPECT_EQ(f->image.depth, pattern_depth(kW, kH, k)) << "frame " << k;
    EXPECT_NEAR(f->timestamp_s, 1305031102.175304 + k / 30.0, 1e-6);
    EXPECT_DOUBLE_EQ(f->depth_scale_m, 1.0 / 5000.0);
    EXPECT_TRUE(f->depth_aligned_to_color);
    EXPECT_FALSE(f->tcp_pose.has_value());
    // fr1 from the directory's name
    EXPECT_DOUBLE_EQ(f->intrinsics.fx, 517.3);
    EXPECT_DOUBLE_EQ(f->intrinsics.cy, 255.3);
  }
  EXPECT_FALSE(source.next().has_value());
}

TEST(CameraTumSource, RecordsADemonstrationWithTheCallersPose) {
  const fs::path dir = write_sequence("record");
  TumSource source(dir, {{}, 0.02, {}, "fr3"});
  RecordOptions options;
  options.scenario = "tum import";
  int calls = 0;
  options.capture_pose = [&](const CameraFrame&) {
    ++calls;
    return CapturePose{{0.4, -0.1, 0.3, 0.0, 3.1, 0.0}, {0, -1.5, 1.5, -1.5, -1.5, 0.1}};
  };
  const fs::path out = fresh_dir("record_out") / "demo";
  const RecordResult result = record_demonstration(source, out, options);
  EXPECT_EQ(result.frames, 4U);
  EXPECT_EQ(calls, 4);
  const auto meta = recording::read_demonstration_meta(out);
  EXPECT_EQ(meta.source, "tum");
  EXPECT_EQ(meta.scenario, "tum import");
  ASSERT_EQ(meta.frames.size(), 4U);
  EXPECT_DOUBLE_EQ(meta.depth_scale_m, 0.0002);
  EXPECT_DOUBLE_EQ(meta.intrinsics.fx, 535.4);  // fr3, as asked
  EXPECT_EQ(meta.intrinsics.width, kW);
  EXPECT_DOUBLE_EQ(meta.frames[2].tcp_pose[4], 3.1);
  EXPECT_DOUBLE_EQ(meta.frames[2].joints[5], 0.1);
  const auto f = recording::read_frame(out, meta, 3);
  EXPECT_EQ(f.rgb, pattern_rgb(kW, kH, 4));
  EXPECT_EQ(f.depth, pattern_depth(kW, kH, 4));

  // Only the first N frames when asked.
  TumSource again(dir, {{}, 0.02, {}, "fr1"});
  RecordOptions two;
  two.frames = 2;
  EXPECT_EQ(record_demonstration(again, fresh_dir("record_two") / "demo", two).frames, 2U);
}

TEST(CameraTumSource, AssociationToleranceDecidesThePairs) {
  const fs::path dir = write_sequence("tolerance");
  TumSource wide(dir, {{}, 0.03, {}, {}});
  wide.open();
  EXPECT_EQ(wide.frames(), std::optional<std::size_t>(5));  // colour 3's depth is 25 ms late
  TumSource narrow(dir, {{}, 0.005, {}, {}});
  const std::string e = input_error([&] { narrow.open(); });
  EXPECT_TRUE(contains(e, "no colour image has a depth image within")) << e;
  EXPECT_TRUE(contains(e, "0.007")) << e;  // the closest gap
  EXPECT_TRUE(contains(e, "rgb.txt")) << e;
}

TEST(CameraTumSource, ReadsAnAssociationsFileInEitherOrder) {
  const fs::path dir = write_sequence("associations");
  // Depth first (associate.py depth.txt rgb.txt), frames 1 and 3 only.
  std::string text;
  for (int k : {1, 3}) {
    char stamp[64], dstamp[64];
    std::snprintf(stamp, sizeof stamp, "%.6f", 1305031102.175304 + k / 30.0);
    std::snprintf(dstamp, sizeof dstamp, "%.6f",
                  1305031102.175304 + k / 30.0 + (k == 3 ? 0.025 : 0.007));
    text += std::string(dstamp) + " depth/" + dstamp + ".png " + stamp + " rgb/" + stamp + ".png\n";
  }
  write_text(dir / "associations.txt", text);
  TumSource source(dir, {"associations.txt", 0.02, {}, {}});
  source.open();
  ASSERT_EQ(source.frames(), std::optional<std::size_t>(2));
  EXPECT_EQ(source.next()->image.rgb, pattern_rgb(kW, kH, 1));
  EXPECT_EQ(source.next()->image.depth, pattern_depth(kW, kH, 3));

  write_text(dir / "bad_assoc.txt", "1.0 rgb/a.png 1.0 rgb/b.png\n");
  TumSource bad(dir, {"bad_assoc.txt", 0.02, {}, {}});
  const std::string e = input_error([&] { bad.open(); });
  EXPECT_TRUE(contains(e, "bad_assoc.txt: field 'line 1'")) << e;
  EXPECT_TRUE(contains(e, "cannot tell the depth image")) << e;
}

TEST(CameraTumSource, IntrinsicsFromAFileOrByName) {
  const fs::path dir = write_sequence("intrinsics");
  write_text(dir / "camera.json",
             R"({"camera": {"width": 640, "height": 480, "fx": 7.5, "fy": 7.6, "cx": 3.9, "cy": 2.9,
                 "distortion": [0, 0, 0, 0, 0]}})");
  TumSource from_file(dir, {{}, 0.02, dir / "camera.json", "fr2"});
  EXPECT_DOUBLE_EQ(from_file.next()->intrinsics.fy, 7.6);  // the file wins over the name

  EXPECT_DOUBLE_EQ(tum_intrinsics("fr2").fx, 520.9);
  EXPECT_DOUBLE_EQ(tum_intrinsics("ros").cx, 319.5);
  EXPECT_TRUE(contains(input_error([] { tum_intrinsics("fr4"); }), "unknown TUM camera 'fr4'"));

  write_text(dir / "bad.json", R"({"width": 8, "height": 6, "fx": -1, "fy": 7, "cx": 4, "cy": 3})");
  const std::string e = input_error([&] { read_intrinsics_file(dir / "bad.json"); });
  EXPECT_TRUE(contains(e, "field 'fx'")) << e;

  // The intrinsics must be for the images' size.
  write_text(dir / "qvga.json",
             R"({"width": 320, "height": 240, "fx": 5, "fy": 5, "cx": 4, "cy": 3})");
  TumSource qvga(dir, {{}, 0.02, dir / "qvga.json", {}});
  const std::string size = input_error([&] { qvga.next(); });
  EXPECT_TRUE(contains(size, "the image is 640x480 but the intrinsics are for 320x240")) << size;
}

TEST(CameraTumSource, NamesTheCameraWhenTheDirectoryDoesNot) {
  const fs::path seq = write_sequence("unnamed");
  const fs::path dir = seq.parent_path() / "my_sequence";
  fs::rename(seq, dir);
  TumSource source(dir);
  const std::string e = input_error([&] { source.open(); });
  EXPECT_TRUE(contains(e, "field 'intrinsics'")) << e;
  EXPECT_TRUE(contains(e, "fr1, fr2, fr3 or ros")) << e;
}

TEST(CameraTumSource, MissingRgbTxt) {
  const fs::path dir = write_sequence("no_rgb_txt");
  fs::remove(dir / "rgb.txt");
  TumSource source(dir);
  const std::string e = input_error([&] { source.open(); });
  EXPECT_TRUE(contains(e, (dir / "rgb.txt").string() + ": is missing")) << e;
  EXPECT_TRUE(contains(e, "rgb.txt, depth.txt, rgb/ and depth/")) << e;
}

TEST(CameraTumSource, MalformedListLine) {
  const fs::path dir = write_sequence("bad_line");
  std::ofstream(dir / "depth.txt", std::ios::app) << "yesterday depth/x.png\n";
  TumSource source(dir);
  const std::string e = input_error([&] { source.open(); });
  EXPECT_TRUE(contains(e, "depth.txt: field 'line 10': 'yesterday' is not a timestamp")) << e;
}

TEST(CameraTumSource, EightBitDepthIsRefused) {
  const fs::path dir = write_sequence("depth8");
  char dstamp[64];
  std::snprintf(dstamp, sizeof dstamp, "%.6f", 1305031102.175304 + 0.007);
  const fs::path depth = dir / "depth" / (std::string(dstamp) + ".png");
  ASSERT_TRUE(cv::imwrite(depth.string(), cv::Mat(kH, kW, CV_8UC1, cv::Scalar(7))));
  TumSource source(dir);
  const std::string e = input_error([&] { source.next(); });
  EXPECT_TRUE(contains(e, depth.string() + ": depth must be a 16-bit single-channel PNG")) << e;
}

TEST(CameraTumSource, ColourAndDepthOfDifferentSizes) {
  const fs::path dir = write_sequence("sizes");
  char stamp[64];
  std::snprintf(stamp, sizeof stamp, "%.6f", 1305031102.175304);
  write_color(dir / "rgb" / (std::string(stamp) + ".png"), 0, 642, 480);
  TumSource source(dir);
  const std::string e = input_error([&] { source.next(); });
  EXPECT_TRUE(contains(e, "depth is 640x480 but its colour image")) << e;
  EXPECT_TRUE(contains(e, "is 642x480")) << e;
}

TEST(CameraTumSource, MissingImageFile) {
  const fs::path dir = write_sequence("missing_png");
  char stamp[64];
  std::snprintf(stamp, sizeof stamp, "%.6f", 1305031102.175304);
  fs::remove(dir / "rgb" / (std::string(stamp) + ".png"));
  TumSource source(dir);
  const std::string e = input_error([&] { source.next(); });
  EXPECT_TRUE(contains(e, std::string(stamp) + ".png: cannot read the colour image")) << e;
}

TEST(CameraTumSource, NotADirectory) {
  TumSource source(fresh_dir("nothing") / "rgbd_dataset_freiburg1_none");
  EXPECT_TRUE(contains(input_error([&] { source.open(); }), "is not a directory"));
}

}  // namespace
}  // namespace drawerbench::camera
