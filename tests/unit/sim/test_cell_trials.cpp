// The cell's demonstrations (issue: force control must matter here as on the real robot), on the
// fast clock with the thesis's scenario.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "core/sim/cell_trials.hpp"
#include "core/sim/dashboard_server.hpp"
#include "core/sim/sim_controller.hpp"

namespace drawerbench::sim {
namespace {

CellTrialOptions lower_drawer() {
  CellTrialOptions o;
  o.drawer = "cabinet/lower";
  return o;
}

class CellTrials : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Scenario s = builtin_scenario("thesis_two_drawers");
    CellTrialOptions o = lower_drawer();
    o.misalignment_deg = 5.0;
    o.opening_m = 0.2;
    force_ = new CellTrialResult(run_cell_trial(s, o));
    o.force_mode = false;
    position_ = new CellTrialResult(run_cell_trial(s, o));
  }
  static void TearDownTestSuite() {
    delete force_;
    delete position_;
  }
  static CellTrialResult* force_;
  static CellTrialResult* position_;
};
CellTrialResult* CellTrials::force_ = nullptr;
CellTrialResult* CellTrials::position_ = nullptr;

TEST_F(CellTrials, ForceModeKeepsLateralForceLowAndOpensFully) {
  const CellTrialResult& r = *force_;
  EXPECT_TRUE(r.grasped);
  EXPECT_TRUE(r.opened) << r.stop_reason;
  EXPECT_FALSE(r.protective_stop) << r.stop_reason;
  EXPECT_LT(r.rms_lateral_n, 5.0);
  // 0.2 m along a direction 5 degrees off: the drawer follows the component along its axis.
  EXPECT_GT(r.opening_m, 0.19);
  EXPECT_LE(r.opening_m, 0.2 + 1e-3);
}

TEST_F(CellTrials, PositionControlLoadsTheRailsOrProtectiveStops) {
  const CellTrialResult& r = *position_;
  EXPECT_TRUE(r.grasped);
  EXPECT_TRUE(r.peak_lateral_n > 50.0 || r.protective_stop)
      << "peak " << r.peak_lateral_n << " N, stop: " << r.stop_reason;
  EXPECT_GT(r.rms_lateral_n, 5.0 * force_->rms_lateral_n);
}

TEST(CellTrial, ApproachingTooLowClosesOnNothing) {
  CellTrialOptions o = lower_drawer();
  o.grasp_error_m = Eigen::Vector3d(0.0, 0.0, -0.02);
  const CellTrialResult r = run_cell_trial(builtin_scenario("thesis_two_drawers"), o);
  EXPECT_FALSE(r.grasped);
  EXPECT_EQ(r.phase, "grasp");
  // Fingers B and C (below the handle) close to their request: nothing between them.
  EXPECT_EQ(r.finger_status[1], 3);
  EXPECT_EQ(r.finger_status[2], 3);
  EXPECT_NE(r.gripper_status, 2);  // not "all fingers stopped on an object"
  EXPECT_FALSE(r.protective_stop);
  EXPECT_LT(r.opening_m, 1e-3);
}

TEST(CellTrial, ApproachingTooDeepCollidesAndProtectiveStops) {
  CellTrialOptions o = lower_drawer();
  o.grasp_error_m = Eigen::Vector3d(0.03, 0.0, 0.0);
  const CellTrialResult r = run_cell_trial(builtin_scenario("thesis_two_drawers"), o);
  EXPECT_TRUE(r.protective_stop);
  EXPECT_EQ(r.phase, "approach");
  EXPECT_NE(r.stop_reason.find("collision"), std::string::npos) << r.stop_reason;
  EXPECT_GT(r.peak_contact_n, 20.0);
  bool reported = false;
  for (const auto& m : r.messages)
    reported = reported || m.find("protective_stop") != std::string::npos;
  EXPECT_TRUE(reported);
}

TEST(CellTrial, SameSeedSameResult) {
  CellTrialOptions o = lower_drawer();
  o.misalignment_deg = 3.0;
  o.opening_m = 0.1;
  const Scenario s = builtin_scenario("thesis_two_drawers");
  const CellTrialResult a = run_cell_trial(s, o);
  const CellTrialResult b = run_cell_trial(s, o);
  EXPECT_EQ(a.peak_lateral_n, b.peak_lateral_n);
  EXPECT_EQ(a.rms_lateral_n, b.rms_lateral_n);
  EXPECT_EQ(a.opening_m, b.opening_m);
  EXPECT_EQ(a.sim_time_s, b.sim_time_s);
  // Another seed draws other sensor noise.
  const CellTrialResult c = run_cell_trial(builtin_scenario("thesis_two_drawers", 99), o);
  EXPECT_NE(a.rms_lateral_n, c.rms_lateral_n);
}

TEST(CellTrial, UnknownDrawerIsAnInputError) {
  CellTrialOptions o;
  o.drawer = "cabinet/middle";
  EXPECT_THROW(run_cell_trial(builtin_scenario("thesis_two_drawers"), o), std::exception);
}

// The same program on the same seed gives identical results in real time and on the fast clock:
// force mode pushes the open fingers against the upper drawer's front with 20 N; the program
// stores what it measured in output registers.
TEST(CellTrial, RealTimeAndFastClockGiveIdenticalResults) {
  const std::string program =
      "def push():\n"
      "  zero_ftsensor()\n"
      "  force_mode(get_actual_tcp_pose(), [0, 0, 1, 0, 0, 0], [0, 0, 20, 0, 0, 0], 2, "
      "[0.1, 0.1, 0.08, 0.6, 0.6, 0.6])\n"
      "  sleep(4.0)\n"
      "  f = get_tcp_force()\n"
      "  tcp = get_actual_tcp_pose()\n"
      "  write_output_float_register(0, f[0])\n"
      "  write_output_float_register(1, f[1])\n"
      "  write_output_float_register(2, f[2])\n"
      "  write_output_float_register(3, tcp[1])\n"
      "  end_force_mode()\n"
      "end\n";
  const Scenario s = builtin_scenario("thesis_two_drawers");
  const auto run = [&](bool realtime) {
    SimController c(s);
    EXPECT_TRUE(c.send_program(program));  // before the first cycle in both modes
    if (realtime) {
      c.start_realtime();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      while (c.program_running()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      c.stop_realtime();
    } else {
      c.step(1);
      while (c.program_running()) c.step(1);
    }
    return c.state();
  };
  const ControllerState fast = run(false);
  const ControllerState real = run(true);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(fast.output_double[i], real.output_double[i]) << i;
  // The push reached the front: about 20 N along the approach axis, measured.
  const Eigen::Vector3d f(fast.output_double[0], fast.output_double[1], fast.output_double[2]);
  EXPECT_NEAR(f.norm(), 20.0, 4.0);
}

// Driving the tool into the cabinet: a collision, a protective stop, and every interface says so.
TEST(CellTrial, ACollisionProtectiveStopsAndTheDashboardSaysSo) {
  SimController c(builtin_scenario("thesis_two_drawers"));
  DashboardServerOptions o;
  o.port = 0;
  DashboardServer dashboard(c, o);
  // From the start pose (0.17 m in front of the lower handle) 0.3 m straight in, along -y_B.
  ASSERT_TRUE(
      c.send_program("def ram():\n"
                     "  p0 = get_actual_tcp_pose()\n"
                     "  movel(pose_add(p0, p[0, -0.3, 0, 0, 0, 0]), a=0.5, v=0.1)\n"
                     "end\n"));
  c.step(1);
  while (c.program_running()) c.step(1);
  const ControllerState st = c.state();
  EXPECT_EQ(st.safety_mode, SafetyMode::kProtectiveStop);
  EXPECT_EQ(dashboard.execute("safetymode"), "Safetymode: PROTECTIVE_STOP");
  EXPECT_NE(c.cell_state().last_protective_stop.find("collision"), std::string::npos);
  bool exception = false;
  for (const auto& e : c.events_after(0)) {
    exception = exception || (e.kind == ControllerEvent::Kind::kRuntimeException &&
                              e.text.find("protective_stop:collision") == 0);
  }
  EXPECT_TRUE(exception);
  // Programs are refused until the stop is unlocked (not before 5 s have passed).
  EXPECT_FALSE(c.send_program("def again():\n  sleep(0.1)\nend\n"));
}

}  // namespace
}  // namespace drawerbench::sim
