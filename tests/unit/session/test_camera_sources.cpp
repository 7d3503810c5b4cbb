// The session's camera sources: the simulated wrist camera as a live CameraSource, recorded into
// a demonstration the detector reads, and capture poses read from a robot's RTDE stream (the
// simulator served on loopback).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "app/session/camera_sources.hpp"
#include "app/session/sim_cell.hpp"
#include "core/camera/demonstration_source.hpp"
#include "core/recording/demonstration.hpp"
#include "core/sim/scenario.hpp"
#include "core/vision/detector.hpp"
#include "tests/support/scratch_dir.hpp"

using namespace drawerbench;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = drawerbench::test::scratch_root("session_test_") / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

sim::Scenario cell_at_recording_pose() {
  sim::Scenario s = sim::builtin_scenario("thesis_two_drawers", 1);
  s.initial_q = s.recording_q;
  return s;
}

}  // namespace

TEST(SimCameraSource, RecordsTheCellWithTheRobotsPose) {
  const sim::Scenario scenario = cell_at_recording_pose();
  session::SimCellServers cell(scenario, 1.0);
  session::SimCameraSource source(scenario, *cell.controller, 7);
  EXPECT_FALSE(source.frames().has_value());  // live
  const fs::path out = scratch("sim_camera");
  camera::RecordOptions ro;
  ro.frames = 5;  // the fewest the detector takes
  const camera::RecordResult r = camera::record_demonstration(source, out, ro);
  ASSERT_EQ(r.frames, 5U);
  const auto meta = recording::read_demonstration_meta(out);
  ASSERT_EQ(meta.frames.size(), 5U);
  EXPECT_EQ(meta.intrinsics.width, 640);
  // The capture pose is the controller's, frame by frame.
  const auto tcp = cell.controller->state().actual_tcp_pose.to_array();
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(meta.frames[4].tcp_pose[i], tcp[i], 1e-6) << i;
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_NEAR(meta.frames[0].joints[i], (*scenario.recording_q)[i], 1e-3) << i;
  // The cabinet is in view: most pixels have depth.
  const recording::Frame f = recording::read_frame(out, meta, 0);
  std::size_t with_depth = 0;
  for (auto d : f.depth) with_depth += d != 0 ? 1 : 0;
  EXPECT_GT(with_depth, f.depth.size() / 2);
  // Nothing moved in front of a standing robot: "unknown" with that reason, not a wrong model.
  const vision::DetectionResult m = vision::detect(vision::load_depth_sequence(out));
  EXPECT_EQ(m.cls, vision::ArticulationClass::kUnknown) << m.reason;
  fs::remove_all(out.parent_path());
}

TEST(RobotCapturePose, FillsEachFrameFromTheRobotsRtdeStream) {
  // A recording made elsewhere (no pose of its own counts here: the robot's replaces it).
  const sim::Scenario scenario = cell_at_recording_pose();
  const fs::path src = scratch("recorded");
  sim::DemoOptions d;
  d.part = "cabinet/lower";
  d.frames = 4;
  sim::write_demonstration(scenario, d, src);

  sim::Scenario moved = scenario;
  (*moved.initial_q)[0] += 0.2;  // the robot somewhere else now
  session::SimCellServers cell(moved, 1.0);
  camera::DemonstrationSource source(src);
  camera::RecordOptions ro;
  ro.capture_pose = session::robot_capture_pose("127.0.0.1", cell.rtde->port());
  const fs::path out = scratch("with_robot_pose");
  ASSERT_EQ(camera::record_demonstration(source, out, ro).frames, 4U);
  const auto meta = recording::read_demonstration_meta(out);
  const auto tcp = cell.controller->state().actual_tcp_pose.to_array();
  for (const auto& f : meta.frames) {
    for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(f.tcp_pose[i], tcp[i], 1e-6) << i;
    EXPECT_NEAR(f.joints[0], (*moved.initial_q)[0], 1e-6);
  }
  fs::remove_all(out.parent_path());
}

TEST(RobotCapturePose, NoRobotAtTheAddressIsAClearError) {
  // A port nothing listens on (bound and closed again by the OS's choice).
  EXPECT_ANY_THROW(session::robot_capture_pose("127.0.0.1", 1));
}
