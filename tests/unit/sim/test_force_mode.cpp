#include <gtest/gtest.h>

#include "core/sim/force_mode.hpp"
#include "core/sim/sim_controller.hpp"

namespace drawerbench::sim {
namespace {

ForceModeSettings compliant_xy() {
  ForceModeSettings s;
  s.selection = {true, true, false, false, false, false};
  s.limits << 0.2, 0.2, 0.1, 0.6, 0.6, 0.35;
  return s;
}

TEST(ForceMode, CompliantAxesYieldToTheExternalForce) {
  ForceModeController fm;
  fm.start(compliant_xy());
  const Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  Vector6d push = Vector6d::Zero();
  push[0] = 20.0;  // the environment pushes the TCP along +x
  for (int i = 0; i < 200; ++i) fm.update(0.0005, push, tcp, Eigen::Vector3d::Zero());
  const Eigen::Isometry3d moved = fm.apply(tcp);
  EXPECT_GT(moved.translation().x(), 0.005);  // gives way
  EXPECT_NEAR(moved.translation().y(), 0.0, 1e-12);
  // A non-compliant axis only yields by the servo stiffness.
  ForceModeController stiff;
  stiff.start(compliant_xy());
  Vector6d down = Vector6d::Zero();
  down[2] = 20.0;
  for (int i = 0; i < 2000; ++i) stiff.update(0.0005, down, tcp, Eigen::Vector3d::Zero());
  EXPECT_NEAR(stiff.apply(tcp).translation().z(), 20.0 / ForceModeController::kServoStiffness,
              1e-5);
}

TEST(ForceMode, SpeedIsLimitedOnCompliantAxes) {
  ForceModeController fm;
  ForceModeSettings s = compliant_xy();
  s.limits[0] = 0.01;
  fm.start(s);
  Vector6d push = Vector6d::Zero();
  push[0] = 500.0;
  for (int i = 0; i < 2000; ++i) {  // 1 s
    fm.update(0.0005, push, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero());
  }
  EXPECT_LE(fm.apply(Eigen::Isometry3d::Identity()).translation().x(), 0.01 + 1e-9);
  EXPECT_GT(fm.apply(Eigen::Isometry3d::Identity()).translation().x(), 0.009);
}

TEST(ForceMode, TargetWrenchIsAppliedAgainstAContact) {
  // A wall at x = 0.01 with 50 kN/m: the robot pushes until it applies the target 15 N.
  ForceModeController fm;
  ForceModeSettings s = compliant_xy();
  s.wrench[0] = 15.0;
  fm.start(s);
  Vector6d f = Vector6d::Zero();
  for (int i = 0; i < 20000; ++i) {
    const double x = fm.apply(Eigen::Isometry3d::Identity()).translation().x();
    f[0] = x > 0.01 ? -50000.0 * (x - 0.01) : 0.0;
    fm.update(0.0005, f, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero());
  }
  EXPECT_NEAR(-f[0], 15.0, 0.5);
}

TEST(ForceMode, DeviationBeyondTheLimitIsReported) {
  ForceModeController fm;
  ForceModeSettings s = compliant_xy();
  s.limits[2] = 0.001;  // 1 mm along the non-compliant z
  fm.start(s);
  Vector6d f = Vector6d::Zero();
  f[2] = 100.0;  // 5 mm of servo yield
  std::string message;
  for (int i = 0; i < 4000 && message.empty(); ++i) {
    message = fm.update(0.0005, f, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero());
  }
  EXPECT_NE(message.find("deviation"), std::string::npos);
  EXPECT_NE(message.find(" z "), std::string::npos) << message;
}

TEST(ForceMode, FrameTypes) {
  ForceModeController fm;
  ForceModeSettings s = compliant_xy();
  s.task_frame = Eigen::Translation3d(1.0, 0.0, 0.0) * Eigen::Isometry3d::Identity();
  s.type = 1;  // y towards the task frame's origin
  fm.start(s);
  const Eigen::Isometry3d tcp = Eigen::Translation3d(0.0, 0.0, 0.0) * Eigen::Isometry3d::Identity();
  Eigen::Matrix3d r = fm.force_frame(tcp, Eigen::Vector3d::Zero());
  EXPECT_NEAR(r.col(1).x(), 1.0, 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  s.type = 3;  // x along the TCP velocity projected on the task frame's x-y plane
  s.task_frame = Eigen::Isometry3d::Identity();
  fm.start(s);
  r = fm.force_frame(tcp, Eigen::Vector3d(0.0, 0.3, 0.2));
  EXPECT_NEAR(r.col(0).y(), 1.0, 1e-12);
  EXPECT_NEAR(r.col(2).z(), 1.0, 1e-12);
  s.type = 2;  // not transformed
  s.task_frame = Eigen::Isometry3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  fm.start(s);
  EXPECT_TRUE(fm.force_frame(tcp, Eigen::Vector3d(1, 0, 0)).isApprox(s.task_frame.linear()));
}

// end_force_mode keeps the robot where compliance took it: no jump back to the program's path.
TEST(ForceMode, EndingForceModeDoesNotJumpBack) {
  SimController c(builtin_scenario("thesis_two_drawers"));
  // Push 20 N forward against the upper drawer's front, then leave force mode.
  ASSERT_TRUE(c.send_program(
      "def push():\n"
      "  zero_ftsensor()\n"
      "  force_mode(get_actual_tcp_pose(), [0, 0, 1, 0, 0, 0], [0, 0, 20, 0, 0, 0], 2, "
      "[0.1, 0.1, 0.08, 0.6, 0.6, 0.6])\n"
      "  sleep(4.0)\n"
      "  a = get_actual_tcp_pose()\n"
      "  write_output_float_register(0, point_dist(a, get_target_tcp_pose()))\n"
      "  end_force_mode()\n"
      "  sync()\n"
      "  b = get_actual_tcp_pose()\n"
      "  write_output_float_register(1, point_dist(a, b))\n"
      "  write_output_float_register(2, point_dist(b, get_target_tcp_pose()))\n"
      "end\n"));
  c.step(1);
  while (c.program_running()) c.step(1);
  const ControllerState s = c.state();
  EXPECT_GT(s.output_double[0], 0.1);   // compliance moved the tool far from the program's pose
  EXPECT_LT(s.output_double[1], 1e-3);  // leaving force mode: no jump
  EXPECT_LT(s.output_double[2], 1e-9);  // the program's target is now where the robot is
  EXPECT_FALSE(s.force_mode_active);
}

}  // namespace
}  // namespace drawerbench::sim
