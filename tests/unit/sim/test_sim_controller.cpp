#include <gtest/gtest.h>

#include <chrono>
#include <numbers>
#include <thread>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/sim/sim_controller.hpp"

using namespace drawerbench;
using namespace drawerbench::sim;

namespace {

std::vector<ControllerEvent> of_kind(const SimController& c, ControllerEvent::Kind k) {
  std::vector<ControllerEvent> out;
  for (const auto& e : c.events_after(0)) {
    if (e.kind == k) out.push_back(e);
  }
  return out;
}

// Steps until the program has ended (or the limit).
std::int64_t run_to_end(SimController& c, std::int64_t max_cycles = 100000) {
  std::int64_t n = 0;
  c.step(1);
  ++n;
  while (c.program_running() && n < max_cycles) {
    c.step(1);
    ++n;
  }
  return n;
}

SimController make(const char* robot = "ur5") {
  return SimController(kinematics::builtin_robot_model(robot));
}

}  // namespace

TEST(SimController, RunsAtTheModelsControlRate) {
  EXPECT_DOUBLE_EQ(make("ur5").cycle_time(), 1.0 / 125.0);
  EXPECT_DOUBLE_EQ(make("ur5e").cycle_time(), 1.0 / 500.0);
}

TEST(SimController, MovejFollowsATrapezoidalProfileAndReachesTheGoal) {
  SimController c = make("ur5e");
  // Base joint 1 rad at v = 1.05 rad/s, a = 1.4 rad/s^2: t = 1/1.05 + 1.05/1.4 = 1.702 s.
  ASSERT_TRUE(c.send_program(
      "def move():\n  movej([1.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0], a=1.4, v=1.05)\nend\n"));
  const std::int64_t cycles = run_to_end(c);
  const ControllerState s = c.state();
  EXPECT_NEAR(s.actual_q[0], 1.0, 1e-12);
  EXPECT_NEAR(s.actual_q[1], -1.5708, 1e-12);
  const double expected_s = 1.0 / 1.05 + 1.05 / 1.4;
  EXPECT_NEAR(static_cast<double>(cycles) * c.cycle_time(), expected_s, 0.02);
  const auto started = of_kind(c, ControllerEvent::Kind::kProgramStarted);
  const auto stopped = of_kind(c, ControllerEvent::Kind::kProgramStopped);
  ASSERT_EQ(started.size(), 1u);
  ASSERT_EQ(stopped.size(), 1u);
  EXPECT_EQ(started[0].text, "move");
  // The TCP pose is the forward kinematics of the joints.
  const auto fk = geometry::to_ur_pose(kinematics::forward_kinematics(c.model(), s.actual_q));
  EXPECT_NEAR(s.actual_tcp_pose.x, fk.x, 1e-12);
}

TEST(SimController, PeakSpeedRespectsTheProgrammedLimit) {
  SimController c = make("ur5e");
  ASSERT_TRUE(c.send_program(
      "def move():\n  movej([2.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0], a=1.0, v=0.5)\nend\n"));
  double peak = 0.0;
  c.step(1);
  while (c.program_running()) {
    c.step(1);
    peak = std::max(peak, std::abs(c.state().actual_qd[0]));
  }
  EXPECT_NEAR(peak, 0.5, 1e-9);
}

TEST(SimController, MovelKeepsTheToolOnAStraightLine) {
  SimController c = make("ur5");
  const auto start = geometry::to_ur_pose(
      kinematics::forward_kinematics(c.model(), {0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0}));
  geometry::UrPose goal = start;
  goal.x += 0.1;
  goal.z -= 0.05;
  ASSERT_TRUE(c.send_program("def line():\n  movel(" + geometry::to_string(goal) +
                             ", a=1.2, v=0.25)\nend\n"));
  c.step(1);
  double worst = 0.0;
  const Eigen::Vector3d a = start.position();
  const Eigen::Vector3d dir = (goal.position() - a).normalized();
  while (c.program_running()) {
    c.step(1);
    const Eigen::Vector3d p = c.state().actual_tcp_pose.position();
    worst = std::max(worst, ((p - a) - (p - a).dot(dir) * dir).norm());
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT((c.state().actual_tcp_pose.position() - goal.position()).norm(), 1e-9);
}

TEST(SimController, TextMessagesAndRegisters) {
  SimController c = make("ur5e");
  c.set_input_int_register(24, 42);
  c.set_input_double_register(30, 2.5);
  ASSERT_TRUE(c.send_program(R"(def io():
  textmsg("in: ", read_input_integer_register(24))
  write_output_integer_register(25, read_input_integer_register(24) + 1)
  write_output_float_register(31, read_input_float_register(30) * 2)
  set_digital_out(3, True)
  sync()
end
)"));
  run_to_end(c);
  const auto msgs = of_kind(c, ControllerEvent::Kind::kTextMessage);
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(msgs[0].text, "in: 42");
  const ControllerState s = c.state();
  EXPECT_EQ(s.output_int[25], 43);
  EXPECT_DOUBLE_EQ(s.output_double[31], 5.0);
  EXPECT_EQ(s.digital_outputs, 8u);
}

TEST(SimController, CompileErrorIsReportedAndTheProgramDoesNotStart) {
  SimController c = make();
  EXPECT_FALSE(c.send_program("def bad():\n  movej([0,0,0,0,0,0])\n  tool_pose()\nend\n"));
  c.step(5);
  EXPECT_FALSE(c.program_running());
  const auto ex = of_kind(c, ControllerEvent::Kind::kRuntimeException);
  ASSERT_EQ(ex.size(), 1u);
  EXPECT_EQ(ex[0].text, "compile_error_name_not_found:tool_pose");
  EXPECT_EQ(ex[0].line, 3);
  EXPECT_TRUE(of_kind(c, ControllerEvent::Kind::kProgramStarted).empty());
}

TEST(SimController, UnreachablePoseStopsTheProgramAndTheRobot) {
  SimController c = make();
  ASSERT_TRUE(c.send_program(R"(def far():
  movej([0.3, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])
  movej(get_inverse_kin(p[2.0, 0.0, 0.3, 0.0, 3.14, 0.0]))
  textmsg("never")
end
)"));
  run_to_end(c);
  const auto ex = of_kind(c, ControllerEvent::Kind::kRuntimeException);
  ASSERT_EQ(ex.size(), 1u);
  EXPECT_EQ(ex[0].text.rfind("runtime_error_inverse_kinematics", 0), 0u) << ex[0].text;
  EXPECT_EQ(ex[0].line, 3);
  EXPECT_TRUE(of_kind(c, ControllerEvent::Kind::kTextMessage).empty());
  // The exception comes before the program-stopped message; the robot is at rest.
  const auto all = c.events_after(0);
  ASSERT_GE(all.size(), 2u);
  EXPECT_EQ(all[all.size() - 2].kind, ControllerEvent::Kind::kRuntimeException);
  EXPECT_EQ(all.back().kind, ControllerEvent::Kind::kProgramStopped);
  c.step(50);
  for (double v : c.state().actual_qd) EXPECT_EQ(v, 0.0);
  EXPECT_NEAR(c.state().actual_q[0], 0.3, 1e-12);
}

TEST(SimController, JointLimitViolationIsARuntimeError) {
  SimController c = make();
  ASSERT_TRUE(c.send_program("def lim():\n  movej([7.0, 0, 0, 0, 0, 0])\nend\n"));
  run_to_end(c);
  const auto ex = of_kind(c, ControllerEvent::Kind::kRuntimeException);
  ASSERT_EQ(ex.size(), 1u);
  EXPECT_EQ(ex[0].text.rfind("runtime_error_joint_limit", 0), 0u);
}

TEST(SimController, ThreadsRunInLockstepAndEndWithTheirProgram) {
  SimController c = make("ur5e");
  ASSERT_TRUE(c.send_program(R"(def threads():
  global ticks = 0
  thread counter():
    while True:
      ticks = ticks + 1
      write_output_integer_register(24, ticks)
      sync()
    end
  end
  thread short():
    sleep(0.01)
    write_output_integer_register(26, 7)
  end
  h = run counter()
  s = run short()
  join s
  sleep(0.1)
  kill h
  write_output_integer_register(25, ticks)
  sleep(0.02)
end
)"));
  run_to_end(c);
  const ControllerState st = c.state();
  EXPECT_EQ(st.output_int[26], 7);
  // The counter ran once per cycle for the join (~0.01 s) plus 0.1 s at 500 Hz, then stopped.
  EXPECT_GE(st.output_int[25], 54);
  EXPECT_LE(st.output_int[25], 57);
  EXPECT_EQ(st.output_int[24], st.output_int[25]);  // killed: no more ticks after that
  EXPECT_TRUE(of_kind(c, ControllerEvent::Kind::kRuntimeException).empty());
}

TEST(SimController, RuntimeErrorInAThreadStopsTheProgram) {
  SimController c = make();
  ASSERT_TRUE(c.send_program(R"(def t():
  thread bad():
    sleep(0.05)
    x = [1][3]
  end
  h = run bad()
  while True:
    sync()
  end
end
)"));
  run_to_end(c, 2000);
  EXPECT_FALSE(c.program_running());
  const auto ex = of_kind(c, ControllerEvent::Kind::kRuntimeException);
  ASSERT_EQ(ex.size(), 1u);
  EXPECT_EQ(ex[0].line, 4);
}

TEST(SimController, ANewProgramReplacesTheRunningOne) {
  SimController c = make();
  ASSERT_TRUE(c.send_program("def first():\n  while True:\n    sync()\n  end\nend\n"));
  c.step(10);
  EXPECT_EQ(c.state().program_name, "first");
  ASSERT_TRUE(c.send_program("def second():\n  textmsg(\"second\")\n  sleep(0.1)\nend\n"));
  c.step(3);
  EXPECT_EQ(c.state().program_name, "second");
  run_to_end(c);
  const auto stopped = of_kind(c, ControllerEvent::Kind::kProgramStopped);
  ASSERT_EQ(stopped.size(), 2u);
  EXPECT_EQ(stopped[0].text, "first");
  EXPECT_EQ(stopped[1].text, "second");
}

TEST(SimController, StopProgramEndsAnEndlessProgram) {
  SimController c = make();
  ASSERT_TRUE(c.send_program(
      "def spin():\n  while True:\n    speedj([0.2, 0, 0, 0, 0, 0], 1.0, 0.008)\n  end\nend\n"));
  c.step(100);
  EXPECT_TRUE(c.program_running());
  EXPECT_GT(c.state().actual_qd[0], 0.1);
  c.stop_program();
  c.step(200);
  EXPECT_FALSE(c.program_running());
  EXPECT_EQ(c.state().actual_qd[0], 0.0);
}

TEST(SimController, FastClockRunsAreDeterministic) {
  const char* program = R"(def d():
  global n = 0
  thread t():
    while True:
      n = n + 1
      sync()
    end
  end
  h = run t()
  movej([0.5, -1.2, 1.3, -1.6, -1.5, 0.2], a=2.0, v=1.0)
  movel(pose_trans(get_actual_tcp_pose(), p[0, 0, 0.05, 0, 0, 0]), a=1.0, v=0.1)
  write_output_integer_register(24, n)
end
)";
  std::vector<std::pair<std::int64_t, std::int32_t>> runs;
  ControllerState first;
  for (int k = 0; k < 2; ++k) {
    SimController c = make("ur5e");
    ASSERT_TRUE(c.send_program(program));
    const std::int64_t cycles = run_to_end(c);
    runs.emplace_back(cycles, c.state().output_int[24]);
    if (k == 0) {
      first = c.state();
    } else {
      EXPECT_EQ(c.state().actual_q, first.actual_q);
    }
  }
  EXPECT_EQ(runs[0], runs[1]);
  EXPECT_GT(runs[0].second, 100);
}

TEST(SimController, RealTimeModeRunsAProgram) {
  SimController c = make("ur5e");
  ASSERT_TRUE(
      c.send_program("def rt():\n  sleep(0.2)\n  write_output_integer_register(24, 1)\nend\n"));
  c.start_realtime();
  for (int i = 0; i < 300 && c.state().output_int[24] != 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  c.stop_realtime();
  EXPECT_EQ(c.state().output_int[24], 1);
}

TEST(SimController, ESeriesOnlyBuiltins) {
  SimController cb3 = make("ur5");
  EXPECT_FALSE(cb3.send_program("def g():\n  force_mode_set_gain_scaling(1.0)\nend\n"));
  SimController e = make("ur5e");
  EXPECT_TRUE(e.send_program("def g():\n  force_mode_set_gain_scaling(1.0)\nend\n"));
}

namespace {

struct BlendRun {
  std::int64_t cycles = 0;
  double min_speed_near_corner = 1e9;  // TCP speed while within 5 cm of the corner
  double min_distance_to_corner = 1e9;
  Joints final_q{};
};

BlendRun run_corner(const std::string& move, double r) {
  SimController c = make();
  const std::string rr = r > 0.0 ? ", r=" + std::to_string(r) : "";
  const std::string program =
      "def corner():\n"
      "  " +
      move + "(p[-0.35, -0.25, 0.40, 0, 3.1416, 0], a=1.2, v=0.25" + rr +
      ")\n"
      "  " +
      move +
      "(p[-0.35, -0.25, 0.25, 0, 3.1416, 0], a=1.2, v=0.25)\n"
      "end\n";
  // Start at the first goal's neighbourhood: a straight move from the home pose.
  EXPECT_TRUE(c.send_program("def start():\n  movej(p[-0.20, -0.25, 0.40, 0, 3.1416, 0])\nend\n"));
  run_to_end(c);
  EXPECT_TRUE(c.send_program(program));
  BlendRun out;
  const Eigen::Vector3d corner(-0.35, -0.25, 0.40);
  c.step(1);
  while (c.program_running() && out.cycles < 20000) {
    c.step(1);
    ++out.cycles;
    const ControllerState s = c.state();
    const Eigen::Vector3d p(s.actual_tcp_pose.x, s.actual_tcp_pose.y, s.actual_tcp_pose.z);
    const double d = (p - corner).norm();
    out.min_distance_to_corner = std::min(out.min_distance_to_corner, d);
    const double speed =
        Eigen::Vector3d(s.actual_tcp_speed[0], s.actual_tcp_speed[1], s.actual_tcp_speed[2]).norm();
    if (d < 0.05) out.min_speed_near_corner = std::min(out.min_speed_near_corner, speed);
  }
  out.final_q = c.state().actual_q;
  return out;
}

}  // namespace

TEST(SimController, BlendRadiusCutsTheCornerWithoutStopping) {
  for (const std::string move : {"movel", "movej"}) {
    const BlendRun sharp = run_corner(move, 0.0);
    const BlendRun blended = run_corner(move, 0.03);
    EXPECT_LT(sharp.min_speed_near_corner, 1e-3) << move;    // stops at the corner
    EXPECT_GT(blended.min_speed_near_corner, 0.02) << move;  // keeps moving through it
    EXPECT_LT(blended.cycles, sharp.cycles) << move;
    EXPECT_LT(sharp.min_distance_to_corner, 1e-4) << move;
    EXPECT_GT(blended.min_distance_to_corner, 1e-3) << move;  // cut the corner
    EXPECT_LT(blended.min_distance_to_corner, 0.03) << move;  // within the radius
    for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(blended.final_q[i], sharp.final_q[i], 1e-9);
  }
}

TEST(SimController, NegativeBlendRadiusIsARuntimeError) {
  SimController c = make();
  EXPECT_TRUE(c.send_program("def b():\n  movej([0, -1.5, 1.5, -1.5, -1.5, 0], r=-0.1)\nend\n"));
  run_to_end(c);
  const auto errors = of_kind(c, ControllerEvent::Kind::kRuntimeException);
  ASSERT_EQ(errors.size(), 1U);
  EXPECT_NE(errors[0].text.find("blend radius"), std::string::npos);
}

// get_tcp_force: the sensor less the payload the controller was told about, less the zero.
TEST(SimController, TcpForceCompensatesThePayloadAndZeroes) {
  Scenario s = empty_scenario();
  s.tool.ft_sensor.noise_force_n.setZero();
  s.tool.ft_sensor.noise_torque_nm.setZero();
  s.tool.ft_sensor.bias_force_n = Eigen::Vector3d(0.0, 0.0, 2.0);
  SimController c(s);
  ASSERT_TRUE(
      c.send_program("def f():\n"
                     "  a = get_tcp_force()\n"
                     "  write_output_float_register(0, norm([a[0], a[1], a[2]]))\n"
                     "  zero_ftsensor()\n"
                     "  sync()\n"
                     "  b = get_tcp_force()\n"
                     "  write_output_float_register(1, norm([b[0], b[1], b[2]]))\n"
                     "  set_payload(0.0)\n"
                     "  sync()\n"
                     "  d = get_tcp_force()\n"
                     "  write_output_float_register(2, norm([d[0], d[1], d[2]]))\n"
                     "end\n"));
  run_to_end(c);
  const ControllerState st = c.state();
  EXPECT_NEAR(st.output_double[0], 2.0, 1e-6);  // the bias only: the weight is compensated
  EXPECT_NEAR(st.output_double[1], 0.0, 1e-6);  // zeroed
  EXPECT_NEAR(st.output_double[2], s.tool.payload_kg * 9.81, 1e-6);  // told the tool weighs 0
  // The raw FT 300 reading keeps the weight (the stream on port 63351 shows it).
  EXPECT_GT(std::abs(st.ft_sensor_wrench[0]) + std::abs(st.ft_sensor_wrench[1]) +
                std::abs(st.ft_sensor_wrench[2]),
            s.tool.payload_kg * 9.81 - 3.0);
}
