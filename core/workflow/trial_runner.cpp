#include "core/workflow/trial_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/common/text.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/robot/force_log.hpp"

namespace drawerbench::workflow {

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// The program's progress codes in output_int_register_24.
constexpr int kRegister = 24;
constexpr int kFirstDone = 100;  // motion programs end with 100, 101, ... (one code each, so
                                 // that a stale sample of the previous program never counts)
constexpr int kOpened = 1;       // open/close program: opening waypoints done, holding
constexpr int kClosed = 2;       // closing waypoints done, holding
constexpr int kReleased = 3;     // force mode ended
// The camera's estimate of the part's state counts in a verification from this confidence on.
constexpr double kMinSeenConfidence = 0.6;

struct Failure {
  std::string why;
  bool protective = false, watchdog = false, operator_stop = false;
};

}  // namespace

std::string to_string(TrialStep s) {
  switch (s) {
    case TrialStep::kLookAgain:
      return "look again";
    case TrialStep::kApproach:
      return "approach";
    case TrialStep::kPreGrasp:
      return "pre-grasp";
    case TrialStep::kZeroSensor:
      return "zero sensor";
    case TrialStep::kGrasp:
      return "grasp";
    case TrialStep::kVerifyGrip:
      return "verify grip";
    case TrialStep::kOpen:
      return "open";
    case TrialStep::kVerifyOpen:
      return "verify open";
    case TrialStep::kClose:
      return "close";
    case TrialStep::kVerifyClosed:
      return "verify closed";
    case TrialStep::kRelease:
      return "release";
    case TrialStep::kRetreat:
      return "retreat";
  }
  return "?";
}

struct TrialRunner::Impl {
  TrialRobot& robot;
  TrialGripper& gripper;
  TrialCamera& camera;
  const kinematics::RobotModel& model;
  TrialOptions o;
  std::ofstream events;
  std::ofstream scripts;
  std::unique_ptr<robot::ForceLogWriter> log;
  Eigen::Isometry3d T_B_A = Eigen::Isometry3d::Identity();
  std::string phase = "idle";
  RobotSample last;
  bool have_sample = false;
  TrialResult* result = nullptr;
  double sum_lateral_sq = 0.0;
  std::size_t lateral_count = 0;
  bool measure_forces = false;
  double grasp_axis_position = 0.0;
  int next_done = kFirstDone;
  // Doors: the hinge and the grasp pose; the task frame turns with the door.
  std::optional<planning::DoorHinge> door;
  Eigen::Isometry3d grasp_T_B_T = Eigen::Isometry3d::Identity();

  // The door's angle the TCP's rotation from the grasp pose implies (doors only).
  double door_angle(const Eigen::Isometry3d& T_B_T) const {
    return planning::door_angle_from_tcp(*door, grasp_T_B_T, T_B_T);
  }
  // The task frame's rotation for a sample: the drawer frame A, or the door's frame turned to
  // the angle the TCP shows while it holds the handle (closed before and after).
  Eigen::Matrix3d task_rotation(const Eigen::Isometry3d& T_B_T) const {
    if (!door) return T_B_A.linear();
    return planning::door_task_frame(*door, measure_forces ? door_angle(T_B_T) : 0.0).linear();
  }

  Impl(TrialRobot& r, TrialGripper& g, TrialCamera& c, const kinematics::RobotModel& m,
       TrialOptions opt)
      : robot(r), gripper(g), camera(c), model(m), o(std::move(opt)) {
    if (!o.folder.empty()) {
      std::filesystem::create_directories(o.folder);
      events.open(o.folder / "events.jsonl", std::ios::app);
      scripts.open(o.folder / "script.urscript", std::ios::app);
    }
  }

  void event(const std::string& step, const std::string& state, const std::string& detail) {
    const nlohmann::json j = {{"time_s", now_s()},
                              {"controller_time_s", have_sample ? last.timestamp_s : 0.0},
                              {"step", step},
                              {"state", state},
                              {"detail", detail}};
    if (events.is_open()) {
      events << j.dump() << "\n";
      events.flush();
    }
    if (o.progress) o.progress(step + ": " + state + (detail.empty() ? "" : " (" + detail + ")"));
  }

  void send(const std::string& script) {
    if (scripts.is_open()) {
      scripts << script << "\n";
      scripts.flush();
    }
    robot.send_program(script);
  }

  // Takes the robot's samples: logs them, runs the watchdog. A failure when something is wrong.
  std::optional<Failure> poll() {
    for (const RobotSample& s : robot.take_samples()) {
      last = s;
      have_sample = true;
      ++result->samples;
      // The TCP force in the task frame: the drawer's (x_A axial, y_A and z_A lateral) or the
      // door's turned with it (x_D along the arc, y_D radial and z_D along the hinge lateral).
      const Eigen::Matrix3d R_B_K = task_rotation(s.T_B_T);
      const Eigen::Vector3d f_B(s.tcp_force[0], s.tcp_force[1], s.tcp_force[2]);
      const Eigen::Vector3d f_A = R_B_K.transpose() * f_B;
      const double lateral = std::hypot(f_A.y(), f_A.z());
      const double axial = std::abs(f_A.x());
      if (log || o.on_sample) {
        robot::ForceLogSample row;
        row.host_time_s = s.host_time_s;
        row.source_time_s = s.timestamp_s;
        row.phase = phase;
        const Eigen::Matrix3d R_T_B = s.T_B_T.linear().transpose();
        const Eigen::Vector3d fT = R_T_B * f_B;
        const Eigen::Vector3d mT =
            R_T_B * Eigen::Vector3d(s.tcp_force[3], s.tcp_force[4], s.tcp_force[5]);
        row.wrench_sensor = {fT.x(), fT.y(), fT.z(), mT.x(), mT.y(), mT.z()};
        const Eigen::Vector3d mA =
            R_B_K.transpose() * Eigen::Vector3d(s.tcp_force[3], s.tcp_force[4], s.tcp_force[5]);
        row.wrench_task = robot::Wrench{f_A.x(), f_A.y(), f_A.z(), mA.x(), mA.y(), mA.z()};
        row.tcp_pose = geometry::to_ur_pose(s.T_B_T);
        if (log) log->write(row);
        if (o.on_sample) o.on_sample(s, row);
      }
      if (measure_forces) {
        result->peak_lateral_n = std::max(result->peak_lateral_n, lateral);
        result->peak_axial_n = std::max(result->peak_axial_n, axial);
        sum_lateral_sq += lateral * lateral;
        ++lateral_count;
        if (door) {
          // The angle achieved: the TCP's rotation about the hinge; the grasp point's arc.
          result->opening_achieved_rad =
              std::max(result->opening_achieved_rad, door_angle(s.T_B_T));
          result->opening_achieved_m = result->opening_achieved_rad * door->handle_radius_m;
        } else {
          // The opening achieved: the TCP's travel against x_A.
          const double along = -(T_B_A.inverse() * s.T_B_T.translation()).x();
          result->opening_achieved_m =
              std::max(result->opening_achieved_m, along - grasp_axis_position);
        }
      }
      if (s.safety_mode == 3 || s.safety_mode == 6 || s.safety_mode == 7) {
        return Failure{
            "protective stop (safety mode " + std::to_string(s.safety_mode) +
                "): clear it on the pendant or with the dashboard (unlock protective stop "
                "after 5 s), check what the tool touched, then run the trial again",
            true};
      }
      if (measure_forces && (lateral > o.lateral_limit_n || axial > o.axial_limit_n)) {
        return Failure{"force watchdog: lateral " + fixed(lateral, 1) + " N (limit " +
                           fixed(o.lateral_limit_n, 0) + "), axial " + fixed(axial, 1) +
                           " N (limit " + fixed(o.axial_limit_n, 0) + ")",
                       false, true};
      }
    }
    for (const std::string& e : robot.take_errors()) return Failure{e};
    if (o.stop != nullptr && o.stop->load())
      return Failure{"stopped by the operator", false, false, true};
    return std::nullopt;
  }

  // Waits until the program reports `code` in the output register.
  std::optional<Failure> wait_for(int code) {
    std::optional<double> start;  // controller time of the first sample seen while waiting
    const auto wall_deadline = std::chrono::steady_clock::now() +
                               std::chrono::seconds(static_cast<int>(o.step_timeout_s) + 30);
    while (true) {
      if (auto f = poll()) return f;
      if (have_sample && last.output_register == code) return std::nullopt;
      if (have_sample && !start) start = last.timestamp_s;
      if ((start && last.timestamp_s - *start > o.step_timeout_s) ||
          std::chrono::steady_clock::now() > wall_deadline) {
        return Failure{"timed out after " + fixed(o.step_timeout_s, 0) + " s"};
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  // In step-through mode, the operator's go for `step`: nullopt to go, else why not (an abort,
  // or what the robot reported while it waited).
  std::optional<Failure> gate(TrialStep step) {
    if (o.step_through && o.go_ready) {
      for (;;) {
        // Waiting for the operator: the robot is still watched, and its samples still logged.
        if (std::optional<Failure> f = poll()) return f;
        const std::optional<bool> decision = o.go_ready(step);
        if (decision && !*decision)
          return Failure{"aborted by the operator before the step", false, false, true};
        if (decision) return std::nullopt;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }
    if (o.step_through && o.go && !o.go(step))
      return Failure{"aborted by the operator before the step", false, false, true};
    return std::nullopt;
  }

  std::optional<Failure> move(const std::string& name, const planning::PlannedPose& target,
                              bool straight) {
    robot::urscript::Program p("drawerbench_" + name);
    p.set_output_register(kRegister, 0);
    if (straight) {
      p.movel(geometry::to_ur_pose(target.T_B_T), o.straight);
    } else {
      p.movej_joints(std::span<const double, 6>(target.q.data(), 6), o.approach);
    }
    const int done = next_done++;
    p.set_output_register(kRegister, done);
    send(p.render());
    return wait_for(done);
  }

  // The drawer's state seen by the camera now, with the model moved into the current camera.
  double seen_state(const vision::DetectionResult& det, const Eigen::Isometry3d& T_T_C,
                    const Eigen::Isometry3d& capture_T_B_T, std::string& note) {
    const auto frame = camera.frame();
    if (!frame || frame->depth_m.empty()) {
      note = "no camera frame";
      return -1.0;
    }
    const Eigen::Isometry3d T_B_Cnow =
        geometry::to_isometry(geometry::UrPose::from_array(frame->tcp_poses.front())) * T_T_C;
    const Eigen::Isometry3d T_Cnow_Ccap = T_B_Cnow.inverse() * capture_T_B_T * T_T_C;
    vision::DetectionResult moved = det;
    moved.T_C_A = (T_Cnow_Ccap * Eigen::Isometry3d(det.T_C_A)).matrix();
    moved.opening_direction_C = T_Cnow_Ccap.linear() * det.opening_direction_C;
    if (det.handle_C) moved.handle_C = T_Cnow_Ccap * *det.handle_C;
    if (det.hinge_point_C) moved.hinge_point_C = T_Cnow_Ccap * *det.hinge_point_C;
    if (det.hinge_axis_C) moved.hinge_axis_C = T_Cnow_Ccap.linear() * *det.hinge_axis_C;
    const vision::StateEstimate e = vision::estimate_state(moved, *frame, 0);
    const auto as_text = [&](double state) {
      return det.cls == vision::ArticulationClass::kDoor ? fixed(state * 180.0 / M_PI, 1) + " deg"
                                                         : fixed(state, 3) + " m";
    };
    if (!e.valid) {
      note = "state not measurable from this view: " + e.reason;
      return -1.0;
    }
    // An estimate the estimator itself doubts does not overrule the robot's own measurement
    // (campaign sample 434: 0.42 m read with confidence 0.31-0.48 from a drawer the robot had
    // opened 0.254 m; every other reading of that campaign had confidence 1).
    if (e.confidence < kMinSeenConfidence) {
      note = "camera unsure: " + as_text(e.state) + " (confidence " + fixed(e.confidence, 2) +
             "), not used";
      return -1.0;
    }
    note = "camera: " + as_text(e.state) + " (confidence " + fixed(e.confidence, 2) + ")";
    return e.state;
  }
};

TrialRunner::TrialRunner(TrialRobot& robot, TrialGripper& gripper, TrialCamera& camera,
                         const kinematics::RobotModel& model, TrialOptions options)
    : impl_(std::make_unique<Impl>(robot, gripper, camera, model, std::move(options))) {}

TrialRunner::~TrialRunner() = default;

std::string TrialRunner::move_joints(TrialStep step, const kinematics::Joints& q) {
  Impl& m = *impl_;
  TrialResult r;  // poll() counts the samples it logs there
  m.result = &r;
  m.measure_forces = false;
  const std::string name = to_string(step);
  std::optional<Failure> f = m.gate(step);
  if (!f) {
    m.phase = name;
    m.event(name, "started", "");
    planning::PlannedPose target;
    target.name = name;
    target.q = q;
    std::string program = name;  // a URScript program name: letters, digits and '_'
    std::replace(program.begin(), program.end(), ' ', '_');
    try {
      f = m.move(program, target, false);
    } catch (const std::exception& e) {
      f = Failure{e.what()};
    }
  }
  m.result = nullptr;
  if (f) {
    m.robot.stop();
    m.event(name, "failed", f->why + " (robot stopped)");
    return f->why;
  }
  m.event(name, "done", "");
  return "";
}

void TrialRunner::log_event(const std::string& step, const std::string& state,
                            const std::string& detail) {
  impl_->event(step, state, detail);
}

TrialResult TrialRunner::run(const planning::TrialPlan& plan, const vision::DetectionResult& det,
                             const Eigen::Isometry3d& T_T_C,
                             const Eigen::Isometry3d& capture_T_B_T) {
  Impl& m = *impl_;
  TrialResult r;
  m.result = &r;
  m.T_B_A = plan.T_B_A;
  m.door = plan.door;
  m.grasp_T_B_T = plan.grasp.T_B_T;
  r.door = plan.door.has_value();
  if (!plan.feasible) {
    r.failed_step = "plan";
    r.comment = "the plan was refused: " + plan.failure + " (" + plan.failed_pose + ")";
    m.event("plan", "refused", r.comment);
    return r;
  }
  if (!m.o.folder.empty()) {
    robot::ForceLogWriterOptions lo;
    lo.source = plan.door ? "RTDE actual_TCP_force (TCP frame); task frame = the door frame D "
                            "turned with the door (the angle from the TCP's rotation), given "
                            "here closed"
                          : "RTDE actual_TCP_force (TCP frame); task frame = the drawer frame A";
    lo.nominal_rate_hz = m.model.controller_rate_hz();
    lo.task_frame = robot::T_B_K(plan.door ? plan.door->T_B_D0 : plan.T_B_A);
    lo.overwrite = true;
    m.log = std::make_unique<robot::ForceLogWriter>(m.o.folder / "force.csv", lo);
  }
  m.grasp_axis_position = -(plan.T_B_A.inverse() * plan.grasp.T_B_T.translation()).x();
  bool force_mode_on = false;
  auto stop_robot = [&](const Failure& f, TrialStep step) {
    m.robot.stop();
    r.failed_step = to_string(step);
    r.protective_stop = f.protective;
    r.watchdog = f.watchdog;
    r.stopped_by_operator = f.operator_stop;
    r.comment = to_string(step) + ": " + f.why +
                (force_mode_on ? " (force mode ended, robot stopped)" : " (robot stopped)");
    m.event(to_string(step), "failed", f.why);
  };
  const auto timed = [&](TrialStep step, const std::function<std::optional<Failure>()>& body) {
    if (const std::optional<Failure> f = m.gate(step)) {
      stop_robot(*f, step);
      return false;
    }
    m.phase = to_string(step);
    m.event(m.phase, "started", "");
    const auto t0 = std::chrono::steady_clock::now();
    std::optional<Failure> f;
    try {
      f = body();
    } catch (const std::exception& e) {
      f = Failure{e.what()};
    }
    r.step_durations_s.emplace_back(
        m.phase, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (f) {
      stop_robot(*f, step);
      return false;
    }
    m.event(m.phase, "done", "");
    return true;
  };
  const auto finish = [&] {
    if (m.lateral_count > 0)
      r.rms_lateral_n = std::sqrt(m.sum_lateral_sq / static_cast<double>(m.lateral_count));
    if (m.log) m.log->close();
    m.event("trial", r.completed ? "completed" : "ended", r.comment);
    return r;
  };

  if (!timed(TrialStep::kApproach, [&] { return m.move("approach", plan.pregrasp, false); }))
    return finish();
  if (!timed(TrialStep::kPreGrasp, [&]() -> std::optional<Failure> {
        m.gripper.activate();
        m.gripper.preshape();
        if (const auto s = m.gripper.status(); !s.fault.empty())
          return Failure{"gripper fault: " + s.fault};
        return m.move("pre_grasp", plan.grasp, true);
      }))
    return finish();
  if (!timed(TrialStep::kZeroSensor, [&] {
        robot::urscript::Program p("drawerbench_zero");
        p.set_output_register(kRegister, 0);
        p.sleep(0.2);
        p.zero_ftsensor();
        p.sleep(0.2);
        const int done = m.next_done++;
        p.set_output_register(kRegister, done);
        m.send(p.render());
        return m.wait_for(done);
      }))
    return finish();
  if (!timed(TrialStep::kGrasp, [&]() -> std::optional<Failure> {
        m.gripper.close();
        if (const auto s = m.gripper.status(); !s.fault.empty())
          return Failure{"gripper fault: " + s.fault};
        return m.poll();
      }))
    return finish();
  if (!timed(TrialStep::kVerifyGrip, [&]() -> std::optional<Failure> {
        const GripStatus s = m.gripper.status();
        if (s.fingers_on_object < 2) {
          return Failure{
              "grasp missed: " + std::to_string(s.fingers_on_object) +
              " finger(s) on the handle (the handle may be higher or lower than detected)"};
        }
        r.grasped = true;
        return std::nullopt;
      }))
    return finish();
  // One program from here to the release: force mode stays on while the robot holds the handle,
  // the program waits at hold points for the host's go (input_int_register_24).
  m.robot.set_input_register(0);
  if (!timed(TrialStep::kOpen, [&] {
        robot::urscript::Program p("drawerbench_open_close");
        p.set_output_register(kRegister, 0);
        if (plan.door) {
          // Along the arc: force mode in the door's frame at each segment's middle angle (zero
          // force radially and along the hinge, position along the arc), re-issued per
          // waypoint so that the compliant directions turn with the door; at the hold points the
          // frame at the angle held.
          const auto frame_at = [&](double angle) {
            return robot::urscript::Expr::pose(
                geometry::to_ur_pose(planning::door_task_frame(*plan.door, angle)));
          };
          const auto arc = [&](const std::vector<planning::PlannedPose>& ws, double from) {
            for (const auto& w : ws) {
              p.force_mode(frame_at(0.5 * (from + w.angle_rad)), m.o.door_force);
              p.movej_pose(geometry::to_ur_pose(w.T_B_T), m.o.waypoints);
              from = w.angle_rad;
            }
            p.force_mode(frame_at(from), m.o.door_force);
          };
          arc(plan.opening, 0.0);
          p.set_output_register(kRegister, kOpened);
          p.wait_for_input_register(kRegister, 1);
          arc(plan.closing, plan.opening.empty() ? 0.0 : plan.opening.back().angle_rad);
        } else {
          p.assign("task_frame", robot::urscript::Expr::call("get_actual_tcp_pose"));
          p.force_mode(robot::urscript::Expr::name("task_frame"), m.o.force);
          for (const auto& w : plan.opening)
            p.movej_pose(geometry::to_ur_pose(w.T_B_T), m.o.waypoints);
          p.set_output_register(kRegister, kOpened);
          p.wait_for_input_register(kRegister, 1);
          for (const auto& w : plan.closing)
            p.movej_pose(geometry::to_ur_pose(w.T_B_T), m.o.waypoints);
        }
        p.set_output_register(kRegister, kClosed);
        p.wait_for_input_register(kRegister, 2);
        p.end_force_mode();
        p.set_output_register(kRegister, kReleased);
        p.wait_for_input_register(kRegister, 3);
        m.measure_forces = true;
        force_mode_on = true;
        m.send(p.render());
        return m.wait_for(kOpened);
      }))
    return finish();
  const double expected_open = plan.opening_m;
  const double deg = 180.0 / M_PI;
  if (plan.door && !timed(TrialStep::kVerifyOpen, [&]() -> std::optional<Failure> {
        // The door's angle: the camera's estimate, else the TCP's rotation about the hinge.
        std::string note;
        r.opening_seen_rad = m.seen_state(det, T_T_C, capture_T_B_T, note);
        const double robot_angle = m.door_angle(m.last.T_B_T);
        const double measured = r.opening_seen_rad > -1.0 ? r.opening_seen_rad : robot_angle;
        m.event("verify open", "measured",
                note + "; robot: " + fixed(robot_angle * deg, 1) + " deg; expected " +
                    fixed(plan.opening_rad * deg, 1) + " deg");
        if (std::abs(measured - plan.opening_rad) > m.o.verify_tolerance_rad) {
          return Failure{"the door is open " + fixed(measured * deg, 1) + " deg, expected " +
                         fixed(plan.opening_rad * deg, 1) + " +- " +
                         fixed(m.o.verify_tolerance_rad * deg, 1) +
                         " deg (stuck, or the grasp slipped)"};
        }
        r.opened = true;
        return m.poll();
      }))
    return finish();
  if (!plan.door && !timed(TrialStep::kVerifyOpen, [&]() -> std::optional<Failure> {
        std::string note;
        r.opening_seen_m = m.seen_state(det, T_T_C, capture_T_B_T, note);
        const double measured = r.opening_seen_m >= 0 ? r.opening_seen_m : r.opening_achieved_m;
        m.event("verify open", "measured",
                note + "; robot: " + fixed(r.opening_achieved_m, 3) + " m; expected " +
                    fixed(expected_open, 3) + " m");
        if (std::abs(measured - expected_open) > m.o.verify_tolerance_m) {
          return Failure{"the drawer is open " + fixed(measured, 3) + " m, expected " +
                         fixed(expected_open, 3) + " +- " + fixed(m.o.verify_tolerance_m, 3) +
                         " m (stuck, or the grasp slipped)"};
        }
        r.opened = true;
        return m.poll();
      }))
    return finish();
  if (!timed(TrialStep::kClose, [&] {
        m.robot.set_input_register(1);
        return m.wait_for(kClosed);
      }))
    return finish();
  if (plan.door && !timed(TrialStep::kVerifyClosed, [&]() -> std::optional<Failure> {
        std::string note;
        r.closed_seen_rad = m.seen_state(det, T_T_C, capture_T_B_T, note);
        const double robot_angle = m.door_angle(m.last.T_B_T);
        const double measured = r.closed_seen_rad > -1.0 ? r.closed_seen_rad : robot_angle;
        m.event("verify closed", "measured",
                note + "; robot: " + fixed(robot_angle * deg, 1) + " deg");
        if (std::abs(measured) > m.o.verify_tolerance_rad) {
          return Failure{"the door is still open by " + fixed(measured * deg, 1) + " deg"};
        }
        r.closed = true;
        return m.poll();
      }))
    return finish();
  if (!plan.door && !timed(TrialStep::kVerifyClosed, [&]() -> std::optional<Failure> {
        std::string note;
        r.closed_seen_m = m.seen_state(det, T_T_C, capture_T_B_T, note);
        const double along =
            -(plan.T_B_A.inverse() * m.last.T_B_T.translation()).x() - m.grasp_axis_position;
        const double measured = r.closed_seen_m >= 0 ? r.closed_seen_m : along;
        m.event("verify closed", "measured", note + "; robot: " + fixed(along, 3) + " m");
        if (std::abs(measured) > m.o.verify_tolerance_m) {
          return Failure{"the drawer is still open by " + fixed(measured, 3) + " m"};
        }
        r.closed = true;
        return m.poll();
      }))
    return finish();
  if (!timed(TrialStep::kRelease, [&]() -> std::optional<Failure> {
        // As wide as for the approach, no wider: the retreat passes the same neighbours.
        m.gripper.preshape();
        m.robot.set_input_register(2);
        return m.wait_for(kReleased);
      }))
    return finish();
  m.measure_forces = false;
  force_mode_on = false;
  if (!timed(TrialStep::kRetreat, [&] {
        m.robot.set_input_register(3);
        return m.move("retreat", plan.retreat, true);
      }))
    return finish();
  r.completed = true;
  r.comment = (plan.door ? "opened the door " + fixed(r.opening_achieved_rad * deg, 1) +
                               " deg and closed it"
                         : "opened " + fixed(r.opening_achieved_m, 3) + " m and closed") +
              "; peak lateral force " + fixed(r.peak_lateral_n, 1) + " N";
  return finish();
}

}  // namespace drawerbench::workflow
