// The trial runner on a door, against the simulated controller in-process (fast clock): the plan
// from the door's true geometry with a hinge error, the force-mode arc, verification.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/geometry/ur_pose.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/planning/tcp_to_gripper.hpp"
#include "core/sim/builtin_scenarios.hpp"
#include "core/sim/cell_trials.hpp"
#include "core/sim/sim_controller.hpp"
#include "core/workflow/trial_runner.hpp"

namespace drawerbench::workflow {
namespace {

// The runner's ports over a SimController stepped on the caller's thread: each take_samples()
// advances the cell by a few cycles and returns every cycle's state.
class InProcessRobot : public TrialRobot {
 public:
  explicit InProcessRobot(sim::SimController& c) : c_(c) {}
  std::vector<RobotSample> take_samples() override {
    std::vector<RobotSample> out;
    for (int i = 0; i < 20; ++i) {
      c_.step(1);
      const sim::ControllerState s = c_.state();
      RobotSample r;
      r.timestamp_s = s.timestamp;
      r.q = s.actual_q;
      r.T_B_T = geometry::to_isometry(s.actual_tcp_pose);
      r.tcp_force = s.actual_tcp_force;
      r.safety_mode = static_cast<int>(s.safety_mode);
      r.output_register = s.output_int[24];
      out.push_back(r);
      for (const auto& a : c_.cell_state().articulations) {
        if (a.door) max_door_angle = std::max(max_door_angle, a.position);
      }
    }
    return out;
  }
  void send_program(const std::string& script) override {
    if (!c_.send_program(script)) errors_.push_back("program refused");
  }
  std::vector<std::string> take_errors() override {
    std::vector<std::string> e = std::move(errors_);
    errors_.clear();
    for (const auto& ev : c_.events_after(seen_)) {
      seen_ = ev.sequence;
      if (ev.kind == sim::ControllerEvent::Kind::kRuntimeException)
        e.push_back("program error: " + ev.text);
    }
    return e;
  }
  void set_input_register(int value) override { c_.set_input_int_register(24, value); }
  void stop() override { c_.stop_program(); }
  double max_door_angle = 0.0;

 private:
  sim::SimController& c_;
  std::vector<std::string> errors_;
  std::uint64_t seen_ = 0;
};

class InProcessGripper : public TrialGripper {
 public:
  explicit InProcessGripper(sim::SimController& c) : c_(c) {}
  void activate() override {
    write(sim::GripperCommand::activate());
    until([&] { return c_.gripper().activated(); });
  }
  void open() override {
    write(sim::GripperCommand::pinch(0, 255, 150));
    c_.step(2);
    until([&] { return (c_.gripper().input_bytes()[0] >> 6) != 0; });
  }
  void close() override {
    write(sim::GripperCommand::pinch(255, 128, 200));
    c_.step(2);
    until([&] { return (c_.gripper().input_bytes()[0] >> 6) != 0; });
  }
  GripStatus status() override {
    GripStatus s;
    for (int d : c_.gripper().object_status()) s.fingers_on_object += d == 2 ? 1 : 0;
    return s;
  }

 private:
  void write(const std::array<std::uint16_t, 3>& r) {
    c_.gripper().write_output_registers(0, r.data(), static_cast<int>(r.size()));
  }
  template <class F>
  void until(F done) {
    for (int i = 0; i < 5000 && !done(); ++i) c_.step(1);
  }
  sim::SimController& c_;
};

class NoCamera : public TrialCamera {
 public:
  std::optional<vision::DepthSequence> frame() override { return std::nullopt; }
};

// A camera whose frame is depth scattered at random over 0.3-2 m (a sensor seeing through
// smoke, or something in front of the lens): an estimate from it is valid but unsure.
class ScatterCamera : public TrialCamera {
 public:
  explicit ScatterCamera(const Eigen::Isometry3d& T_B_T) : pose_(geometry::to_ur_pose(T_B_T)) {}
  std::optional<vision::DepthSequence> frame() override {
    vision::DepthSequence s;
    s.intrinsics = {160, 120, 150.0, 150.0, 80.0, 60.0};
    std::uint64_t x = 12345;
    std::vector<float> depth(160 * 120);
    for (float& z : depth) {
      x = x * 6364136223846793005ULL + 1442695040888963407ULL;
      z = static_cast<float>(0.3 + 1.7 * static_cast<double>(x >> 11) / 9007199254740992.0);
    }
    s.depth_m.push_back(std::move(depth));
    s.tcp_poses.push_back(pose_.to_array());
    s.timestamps_s.push_back(0.0);
    return s;
  }

 private:
  geometry::UrPose pose_;
};

struct DoorCase {
  sim::Scenario scenario;
  vision::DetectionResult model;  // the door as the detector would give it, camera frame
  Eigen::Isometry3d capture = Eigen::Isometry3d::Identity(), T_T_C = Eigen::Isometry3d::Identity();
};

// The door of the built-in e-Series door cabinet from the simulator's truth, the hinge moved by
// `hinge_error_A` (door frame: x into the cabinet, y across, z up).
DoorCase door_case(const Eigen::Vector3d& hinge_error_A) {
  DoorCase d;
  d.scenario = sim::builtin_scenario("door_cabinet_e_series", 7);
  d.scenario.initial_q = d.scenario.recording_q;  // the robot where it recorded the demonstration
  sim::SimCell cell(d.scenario);
  const auto front = [&](double angle) {
    cell.set_articulation_position("cabinet/door", angle);
    for (const auto& a : cell.articulations())
      if (a.name == "cabinet/door") return a.front_pose;
    return Eigen::Isometry3d::Identity();
  };
  const Eigen::Isometry3d A0 = front(0.0), A1 = front(0.5);
  // The hinge: the fixed line of the rigid motion from closed to open.
  const Eigen::Isometry3d M = A1 * A0.inverse();
  const Eigen::AngleAxisd aa(M.linear());
  const Eigen::Matrix3d I_R = Eigen::Matrix3d::Identity() - M.linear();
  const Eigen::Vector3d point = I_R.completeOrthogonalDecomposition().solve(M.translation());
  d.T_T_C = d.scenario.tool.camera_mount;
  const auto q0 = *d.scenario.initial_q;
  d.capture = kinematics::forward_kinematics(d.scenario.robot, q0);
  const Eigen::Isometry3d T_C_B = (d.capture * d.T_T_C).inverse();
  vision::DetectionResult& m = d.model;
  m.cls = vision::ArticulationClass::kDoor;
  m.confidence = 0.9;
  m.T_C_A = (T_C_B * A0).matrix();
  const sim::DoorSpec& spec = d.scenario.cabinets[0].doors[0];
  m.width_m = spec.width_m;
  m.height_m = spec.height_m;
  m.states_rad = {0.0, 0.6, 1.2, 0.6, 0.0};
  m.hinge_point_C = T_C_B * (point + A0.linear() * hinge_error_A);
  m.hinge_axis_C = T_C_B.linear() * aa.axis();
  m.handle_C = T_C_B * (A0 * Eigen::Vector3d(-spec.handle.standoff_m, spec.handle.offset_m.x(),
                                             spec.handle.offset_m.y()));
  return d;
}

struct Outcome {
  planning::TrialPlan plan;
  TrialResult result;
  double true_max_angle = 0.0, true_final_angle = -1.0;
  std::string script, events;
};

Outcome run_door(const DoorCase& d, const TrialOptions& base, bool scatter_camera = false) {
  Outcome out;
  sim::SimController ctrl(d.scenario);
  InProcessRobot robot(ctrl);
  InProcessGripper gripper(ctrl);
  NoCamera no_camera;
  ScatterCamera scatter(d.capture);
  TrialCamera& camera = scatter_camera ? static_cast<TrialCamera&>(scatter) : no_camera;
  planning::TrialPlanInput in;
  in.T_C_A = Eigen::Isometry3d(d.model.T_C_A);
  in.width_m = d.model.width_m;
  in.height_m = d.model.height_m;
  in.handle_C = d.model.handle_C;
  in.hinge_point_C = d.model.hinge_point_C;
  in.hinge_axis_C = d.model.hinge_axis_C;
  in.largest_angle_seen_rad = 1.2;
  in.T_T_C = d.T_T_C;
  in.T_T_G = d.scenario.tool.gripper_mount;
  in.capture_T_B_T = d.capture;
  planning::TrialPlanOptions po;
  po.body_spheres = planning::thesis_body_spheres(d.T_T_C);
  po.fingertip_spheres = planning::thesis_fingertip_spheres();
  out.plan = planning::plan_door_trial(d.scenario.robot, in, po, ctrl.state().actual_q);
  if (!out.plan.feasible) return out;
  static int counter = 0;
  TrialOptions o = base;
  o.folder = std::filesystem::temp_directory_path() /
             ("door_runner_" + std::to_string(::getpid()) + "_" + std::to_string(++counter));
  TrialRunner runner(robot, gripper, camera, d.scenario.robot, o);
  out.result = runner.run(out.plan, d.model, d.T_T_C, d.capture);
  out.true_max_angle = robot.max_door_angle;
  for (const auto& a : ctrl.cell_state().articulations) {
    if (a.door) out.true_final_angle = a.position;
  }
  std::ifstream ev(o.folder / "events.jsonl");
  out.events.assign(std::istreambuf_iterator<char>(ev), {});
  std::ifstream f(o.folder / "script.urscript");
  out.script.assign(std::istreambuf_iterator<char>(f), {});
  std::filesystem::remove_all(o.folder);
  return out;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

constexpr double kDeg = M_PI / 180.0;

// The detected hinge 2 cm off the true one (on the front face instead of the inner one, and
// 1.5 cm along the door's width): the gripper follows the true arc compliantly.
const Eigen::Vector3d kHingeError(-0.018, 0.015, 0.0);

TEST(DoorRunner, OpensAndClosesADoorAlongTheArcDespiteAHingeError) {
  const DoorCase d = door_case(kHingeError);
  const Outcome out = run_door(d, TrialOptions{});
  ASSERT_TRUE(out.plan.feasible) << out.plan.failed_pose << ": " << out.plan.failure;
  EXPECT_NEAR(out.plan.opening_rad, 60.0 * kDeg, 1e-9);  // 69 seen - 5, capped at 60
  ASSERT_TRUE(out.result.completed) << out.result.comment;
  EXPECT_TRUE(out.result.door);
  EXPECT_TRUE(out.result.grasped && out.result.opened && out.result.closed);
  // The door really turned (the simulator's truth) as planned, and is closed again.
  EXPECT_NEAR(out.true_max_angle, out.plan.opening_rad, 5.0 * kDeg);
  EXPECT_NEAR(out.true_final_angle, 0.0, 3.0 * kDeg);
  EXPECT_NEAR(out.result.opening_achieved_rad, out.plan.opening_rad, 5.0 * kDeg);
  EXPECT_NEAR(out.result.opening_achieved_m,
              out.result.opening_achieved_rad * out.plan.door->handle_radius_m, 1e-9);
  // Compliant radially and along the hinge: small forces across the arc.
  EXPECT_LT(out.result.peak_lateral_n, 15.0);
  EXPECT_GT(out.result.peak_lateral_n, 0.0);
  // One force_mode per arc segment plus one at each hold point, in the door's frame.
  const std::size_t segments = out.plan.opening.size() + out.plan.closing.size();
  EXPECT_EQ(count(out.script, "force_mode(p["), segments + 2);
  EXPECT_EQ(count(out.script, "[0, 1, 1, 0, 0, 0]"), segments + 2);
  EXPECT_EQ(count(out.script, "end_force_mode()"), 1U);
  // No camera: verification fell back on the TCP's rotation about the hinge, and said so.
  EXPECT_LT(out.result.opening_seen_rad, -0.5);
  EXPECT_NE(out.events.find("no camera frame; robot: "), std::string::npos) << out.events;
  EXPECT_NE(out.events.find(" deg; expected "), std::string::npos);
}

TEST(DoorRunner, AnUnsureCameraDoesNotOverruleTheRobotsMeasurement) {
  // The camera's estimate from a frame of scattered depth is valid but unsure (a random angle
  // with little support): the verification says so and goes by the TCP's rotation about the
  // hinge, as without a camera, instead of failing the trial on it.
  const DoorCase d = door_case(kHingeError);
  const Outcome out = run_door(d, TrialOptions{}, true);
  ASSERT_TRUE(out.plan.feasible) << out.plan.failed_pose << ": " << out.plan.failure;
  ASSERT_TRUE(out.result.completed) << out.result.comment;
  EXPECT_TRUE(out.result.opened && out.result.closed);
  EXPECT_LT(out.result.opening_seen_rad, -0.5);
  EXPECT_NE(out.events.find("camera unsure: "), std::string::npos) << out.events;
  EXPECT_NE(out.events.find("), not used; robot: "), std::string::npos) << out.events;
}

TEST(DoorRunner, WithoutComplianceTheSameHingeErrorLoadsTheHinge) {
  const DoorCase d = door_case(kHingeError);
  const Outcome compliant = run_door(d, TrialOptions{});
  TrialOptions stiff;
  stiff.door_force.selection = {0, 0, 0, 0, 0, 0};  // position control along every axis
  stiff.lateral_limit_n = 1000.0;
  stiff.axial_limit_n = 1000.0;
  const Outcome rigid = run_door(d, stiff);
  ASSERT_TRUE(compliant.result.completed) << compliant.result.comment;
  RecordProperty("compliant_peak_lateral_n", std::to_string(compliant.result.peak_lateral_n));
  RecordProperty("rigid_peak_lateral_n", std::to_string(rigid.result.peak_lateral_n));
  EXPECT_GT(rigid.result.peak_lateral_n, 3.0 * compliant.result.peak_lateral_n)
      << "compliant " << compliant.result.peak_lateral_n << " N, rigid "
      << rigid.result.peak_lateral_n << " N (" << rigid.result.comment << ")";
}

TEST(DoorRunner, TheWatchdogStopsAStuckDoor) {
  DoorCase d = door_case(Eigen::Vector3d::Zero());
  d.scenario.cabinets[0].doors[0].coulomb_friction_nm = 150.0;
  const Outcome out = run_door(d, TrialOptions{});
  ASSERT_TRUE(out.plan.feasible) << out.plan.failure;
  EXPECT_FALSE(out.result.completed);
  EXPECT_EQ(out.result.failed_step, "open");
  EXPECT_TRUE(out.result.watchdog || out.result.protective_stop) << out.result.comment;
  EXPECT_NE(out.result.comment.find("stopped"), std::string::npos) << out.result.comment;
  EXPECT_LT(out.true_max_angle, 10.0 * kDeg);
}

// The runner's joint move outside a trial (the second look's): it gets there, waits for the
// operator in step-through mode and stops on the stop flag, logging each.
TEST(TrialRunnerMove, MovesTheArmWaitsForGoAndStops) {
  sim::Scenario sc = sim::builtin_scenario("door_cabinet_e_series", 7);
  sc.initial_q = sc.recording_q;
  const auto folder =
      std::filesystem::temp_directory_path() / ("runner_move_" + std::to_string(::getpid()));
  std::filesystem::remove_all(folder);
  kinematics::Joints target = *sc.initial_q;
  target[0] += 0.2;
  target[3] -= 0.15;
  {
    sim::SimController ctrl(sc);
    InProcessRobot robot(ctrl);
    InProcessGripper gripper(ctrl);
    NoCamera camera;
    TrialOptions o;
    o.folder = folder;
    TrialRunner runner(robot, gripper, camera, sc.robot, o);
    EXPECT_EQ(runner.move_joints(TrialStep::kLookAgain, target), "");
    for (std::size_t j = 0; j < 6; ++j) EXPECT_NEAR(ctrl.state().actual_q[j], target[j], 1e-3) << j;
  }
  std::ifstream ev(folder / "events.jsonl");
  const std::string events{std::istreambuf_iterator<char>(ev), {}};
  EXPECT_NE(events.find(R"("step":"look again","time_s")"), std::string::npos) << events;
  EXPECT_NE(events.find(R"("detail":"","state":"done","step":"look again")"), std::string::npos)
      << events;
  std::ifstream sc_file(folder / "script.urscript");
  const std::string script{std::istreambuf_iterator<char>(sc_file), {}};
  EXPECT_NE(script.find("def drawerbench_look_again():"), std::string::npos) << script;
  EXPECT_NE(script.find("movej("), std::string::npos);
  std::filesystem::remove_all(folder);

  // Step-through: the operator says no; the arm stays.
  {
    sim::SimController ctrl(sc);
    InProcessRobot robot(ctrl);
    InProcessGripper gripper(ctrl);
    NoCamera camera;
    TrialOptions o;
    o.step_through = true;
    std::vector<TrialStep> asked;
    o.go = [&asked](TrialStep s) {
      asked.push_back(s);
      return false;
    };
    TrialRunner runner(robot, gripper, camera, sc.robot, o);
    EXPECT_EQ(runner.move_joints(TrialStep::kLookAgain, target),
              "aborted by the operator before the step");
    ASSERT_EQ(asked.size(), 1U);
    EXPECT_EQ(asked[0], TrialStep::kLookAgain);
    EXPECT_NEAR(ctrl.state().actual_q[0], (*sc.initial_q)[0], 1e-6);
  }
  // The stop flag: the move ends at once, the robot stopped.
  {
    sim::SimController ctrl(sc);
    InProcessRobot robot(ctrl);
    InProcessGripper gripper(ctrl);
    NoCamera camera;
    std::atomic<bool> stop{true};
    TrialOptions o;
    o.stop = &stop;
    TrialRunner runner(robot, gripper, camera, sc.robot, o);
    EXPECT_EQ(runner.move_joints(TrialStep::kLookAgain, target), "stopped by the operator");
    EXPECT_LT(std::abs(ctrl.state().actual_q[0] - (*sc.initial_q)[0]), 0.05);
  }
}

}  // namespace
}  // namespace drawerbench::workflow
