// Playback of our own demonstrations and record_demonstration's contract (any source into the
// demonstration format).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/camera/camera_source.hpp"
#include "core/camera/demonstration_source.hpp"
#include "core/common/input_error.hpp"
#include "core/recording/demonstration.hpp"
#include "tests/unit/camera/camera_test_support.hpp"

namespace drawerbench::camera {
namespace {

using test::fresh_dir;
using test::input_error;
using test::pattern_depth;
using test::pattern_rgb;
namespace fs = std::filesystem;

constexpr int kW = 6, kH = 4;

recording::Frame frame(int k) {
  recording::Frame f;
  f.width = kW;
  f.height = kH;
  f.rgb = pattern_rgb(kW, kH, k);
  f.depth = pattern_depth(kW, kH, k);
  f.labels.assign(static_cast<std::size_t>(kW * kH), 3);
  return f;
}

fs::path write_demo(const std::string& name, int frames) {
  const fs::path dir = fresh_dir(name) / "demo";
  recording::DemonstrationMeta meta;
  meta.intrinsics = {kW, kH, 5.0, 5.0, 3.0, 2.0};
  meta.depth_scale_m = 0.00025;
  recording::DemonstrationWriter w(dir, meta);
  for (int k = 0; k < frames; ++k) {
    w.add(frame(k), 0.1 * k, {0.1 * k, 0.2, 0.3, 0.0, 3.0, 0.0}, {0, -1, 1, -1, -1, 0.01 * k});
  }
  return dir;
}

// A scripted source for record_demonstration's edge cases.
class FakeSource : public CameraSource {
 public:
  std::vector<CameraFrame> frames_;
  bool live = false;
  std::size_t next_ = 0;
  std::string name() const override { return "fake camera"; }
  std::string kind() const override { return "fake"; }
  void open() override {}
  std::optional<std::size_t> frames() const override {
    if (live) return std::nullopt;
    return frames_.size();
  }
  std::optional<CameraFrame> next() override {
    if (next_ >= frames_.size()) return std::nullopt;
    return frames_[next_++];
  }
};

CameraFrame camera_frame(int k, int width = kW) {
  CameraFrame f;
  f.image.width = width;
  f.image.height = kH;
  f.image.rgb = pattern_rgb(width, kH, k);
  f.image.depth = pattern_depth(width, kH, k);
  f.intrinsics = {width, kH, 5.0, 5.0, 3.0, 2.0};
  f.timestamp_s = k;
  return f;
}

TEST(CameraDemonstrationSource, PlaysBackFramesWithTheirPoses) {
  const fs::path dir = write_demo("playback", 3);
  DemonstrationSource source(dir);
  EXPECT_EQ(source.kind(), "demonstration");
  source.open();
  ASSERT_EQ(source.frames(), std::optional<std::size_t>(3));
  for (int k = 0; k < 3; ++k) {
    const auto f = source.next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->image.rgb, pattern_rgb(kW, kH, k));
    EXPECT_EQ(f->image.depth, pattern_depth(kW, kH, k));
    EXPECT_TRUE(f->image.labels.empty());  // ground truth is not camera data
    EXPECT_DOUBLE_EQ(f->depth_scale_m, 0.00025);
    EXPECT_DOUBLE_EQ(f->timestamp_s, 0.1 * k);
    ASSERT_TRUE(f->tcp_pose && f->joints);
    EXPECT_DOUBLE_EQ((*f->tcp_pose)[0], 0.1 * k);
    EXPECT_DOUBLE_EQ((*f->joints)[5], 0.01 * k);
  }
  EXPECT_FALSE(source.next());
}

TEST(CameraDemonstrationSource, RecordingKeepsTheRecordedPoses) {
  const fs::path dir = write_demo("rerecord", 2);
  DemonstrationSource source(dir);
  const fs::path out = fresh_dir("rerecord_out") / "demo";
  const RecordResult r = record_demonstration(source, out);
  EXPECT_EQ(r.frames, 2U);
  const auto meta = recording::read_demonstration_meta(out);
  EXPECT_EQ(meta.source, "demonstration");
  EXPECT_DOUBLE_EQ(meta.frames[1].tcp_pose[0], 0.1);
  EXPECT_TRUE(meta.frames[1].labels.empty());
  EXPECT_EQ(recording::read_frame(out, meta, 1).depth, pattern_depth(kW, kH, 1));
}

TEST(CameraDemonstrationSource, BrokenRecordingNamesTheFile) {
  const fs::path dir = write_demo("broken", 1);
  fs::remove(dir / "meta.json");
  DemonstrationSource source(dir);
  const std::string e = input_error([&] { source.open(); });
  EXPECT_NE(e.find("meta.json"), std::string::npos) << e;
}

TEST(CameraRecord, IdentityPoseWithoutRobotAndNoNaN) {
  FakeSource source;
  source.frames_ = {camera_frame(0), camera_frame(1)};
  const fs::path out = fresh_dir("identity") / "demo";
  record_demonstration(source, out);
  const auto meta = recording::read_demonstration_meta(out);
  EXPECT_EQ(meta.source, "fake");
  for (double v : meta.frames[1].tcp_pose) EXPECT_EQ(v, 0.0);

  FakeSource nan_source;
  nan_source.frames_ = {camera_frame(0)};
  RecordOptions options;
  options.capture_pose = [](const CameraFrame&) {
    CapturePose p;
    p.tcp_pose[3] = std::nan("");
    return p;
  };
  EXPECT_THROW(record_demonstration(nan_source, fresh_dir("nan") / "demo", options),
               std::invalid_argument);
}

TEST(CameraRecord, RefusesChangesMidRecording) {
  FakeSource source;
  source.frames_ = {camera_frame(0), camera_frame(1, kW + 2)};
  const std::string e =
      input_error([&] { record_demonstration(source, fresh_dir("resize") / "demo"); });
  EXPECT_NE(e.find("fake camera: field 'frame 1': the image is 8x4 but the recording started at "
                   "6x4"),
            std::string::npos)
      << e;

  FakeSource scale;
  scale.frames_ = {camera_frame(0), camera_frame(1)};
  scale.frames_[1].depth_scale_m = 0.0002;
  const std::string s =
      input_error([&] { record_demonstration(scale, fresh_dir("rescale") / "demo"); });
  EXPECT_NE(s.find("the depth scale changed"), std::string::npos) << s;
}

TEST(CameraRecord, EmptySourcesLiveSourcesAndOldRecordings) {
  FakeSource empty;
  const std::string e = input_error([&] { record_demonstration(empty, fresh_dir("empty") / "d"); });
  EXPECT_NE(e.find("fake camera: has no frames"), std::string::npos) << e;

  FakeSource live;
  live.live = true;
  live.frames_ = {camera_frame(0)};
  EXPECT_THROW(record_demonstration(live, fresh_dir("live") / "d"), std::invalid_argument);
  RecordOptions one;
  one.frames = 1;
  EXPECT_EQ(record_demonstration(live, fresh_dir("live_one") / "d", one).frames, 1U);

  // The writer refuses a directory that already holds a demonstration.
  const fs::path dir = write_demo("existing", 1);
  FakeSource again;
  again.frames_ = {camera_frame(0)};
  const std::string x = input_error([&] { record_demonstration(again, dir); });
  EXPECT_NE(x.find("already holds a demonstration"), std::string::npos) << x;
}

TEST(CameraRecord, RecordsFrameByFrameAndKeepsWhatWasWrittenWhenAFrameIsRefused) {
  const fs::path dir = fresh_dir("recorder") / "demo";
  DemonstrationRecorder recorder(dir, "fake camera", "fake", "operator-started");
  EXPECT_EQ(recorder.meta(), nullptr);
  EXPECT_FALSE(fs::exists(dir / "meta.json"));  // nothing until the first frame
  CapturePose pose;
  pose.tcp_pose = {0.4, 0.1, 0.5, 0.0, 3.1, 0.0};
  for (int k = 0; k < 3; ++k) {
    recorder.add(camera_frame(k), pose);
    // Each frame is on disk at once: a crash now loses nothing written so far.
    EXPECT_EQ(recording::read_demonstration_meta(dir).frames.size(),
              static_cast<std::size_t>(k + 1));
  }
  EXPECT_EQ(recorder.frames(), 3U);
  // Another camera configuration, or a pose that is not a pose, is refused; the three stay.
  const std::string e = input_error([&] { recorder.add(camera_frame(3, kW + 2), pose); });
  EXPECT_NE(e.find("frame 3"), std::string::npos) << e;
  CapturePose bad = pose;
  bad.joints[2] = std::nan("");
  EXPECT_THROW(recorder.add(camera_frame(3), bad), std::invalid_argument);
  const auto meta = recording::read_demonstration_meta(dir);
  ASSERT_EQ(meta.frames.size(), 3U);
  EXPECT_EQ(meta.source, "fake");
  EXPECT_EQ(meta.scenario, "operator-started");
  EXPECT_DOUBLE_EQ(meta.frames[2].tcp_pose[0], 0.4);
  EXPECT_EQ(recording::read_frame(dir, meta, 2).rgb, pattern_rgb(kW, kH, 2));
  // pose_of: the frame's own pose, zeros where it has none.
  CameraFrame f = camera_frame(0);
  EXPECT_EQ(pose_of(f).tcp_pose, (std::array<double, 6>{}));
  f.tcp_pose = pose.tcp_pose;
  EXPECT_EQ(pose_of(f).tcp_pose, pose.tcp_pose);
}

}  // namespace
}  // namespace drawerbench::camera
