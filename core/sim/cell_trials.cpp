#include "core/sim/cell_trials.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/common/input_error.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/planning/grasp.hpp"
#include "core/planning/opening_trajectory.hpp"
#include "core/robot/drawer_program.hpp"
#include "core/sim/sim_controller.hpp"

namespace drawerbench::sim {

std::array<std::uint16_t, 3> GripperCommand::activate() { return {0x0100, 0x0000, 0x0000}; }

std::array<std::uint16_t, 3> GripperCommand::pinch(int position, int speed, int force) {
  const auto byte = [](int v) { return static_cast<std::uint16_t>(std::clamp(v, 0, 255)); };
  // byte 0: rACT | rMOD = pinch << 1 | rGTO << 3; byte 1 options; byte 2 reserved; 3..5 A.
  return {static_cast<std::uint16_t>((0x01 | (1 << 1) | (1 << 3)) << 8), byte(position),
          static_cast<std::uint16_t>(byte(speed) << 8 | byte(force))};
}

namespace {

struct Runner {
  SimController& ctrl;
  CellTrialResult& result;
  std::uint64_t seen = 0;
  double timeout;

  void collect() {
    for (const auto& e : ctrl.events_after(seen)) {
      seen = e.sequence;
      std::string kind;
      switch (e.kind) {
        case ControllerEvent::Kind::kProgramStarted:
          kind = "program started: ";
          break;
        case ControllerEvent::Kind::kProgramStopped:
          kind = "program stopped: ";
          break;
        case ControllerEvent::Kind::kTextMessage:
          kind = "message: ";
          break;
        case ControllerEvent::Kind::kRuntimeException:
          kind = "runtime exception: ";
          break;
      }
      result.messages.push_back(kind + e.text);
    }
  }
  bool stopped() const { return ctrl.state().safety_mode != SafetyMode::kNormal; }
  bool out_of_time() const { return ctrl.state().timestamp > timeout; }
  // Steps until the condition holds, a protective stop, or the time-out.
  template <class F>
  bool run_until(F done) {
    while (!done()) {
      if (stopped() || out_of_time()) return false;
      ctrl.step(1);
      const CellSnapshot c = ctrl.cell_state();
      result.peak_contact_n = std::max(result.peak_contact_n, c.contact_force_n);
    }
    return true;
  }
  bool run_program(const std::string& source) {
    if (!ctrl.send_program(source)) return false;
    ctrl.step(1);
    return run_until([this] { return !ctrl.program_running(); }) && !stopped();
  }
};

}  // namespace

CellTrialResult run_cell_trial(const Scenario& scenario, const CellTrialOptions& options) {
  if (!(options.opening_m > 0.0) || !(options.step_m > 0.0) || !std::isfinite(options.opening_m)) {
    throw std::invalid_argument("cell trial: opening and step must be positive");
  }
  SimController ctrl(scenario);
  CellTrialResult result;
  Runner run{ctrl, result, 0, options.timeout_s};

  // The drawer and its true grasp.
  const auto arts = ctrl.cell_state().articulations;
  const DrawerSpec* spec = nullptr;
  std::string name;
  for (const auto& cab : scenario.cabinets) {
    for (const auto& d : cab.drawers) {
      const std::string full = cab.name + "/" + d.name;
      if ((options.drawer.empty() && !spec) || options.drawer == full) {
        spec = &d;
        name = full;
      }
    }
  }
  if (!spec) {
    throw InputError(scenario.source, "cabinets",
                     options.drawer.empty() ? "the scenario has no drawer"
                                            : "no drawer called \"" + options.drawer + "\"",
                     "name a drawer as cabinet/drawer");
  }
  Eigen::Isometry3d T_B_A = Eigen::Isometry3d::Identity();
  for (const auto& a : arts) {
    if (a.name == name) T_B_A = a.front_pose;
  }
  const Eigen::Isometry3d T_A_handle(
      Eigen::Translation3d(options.grasp_error_m + Eigen::Vector3d(0.0, spec->handle.offset_m.x(),
                                                                   spec->handle.offset_m.y())));
  const Eigen::Isometry3d T_A_G =
      T_A_handle * planning::thesis_T_A_G(spec->handle.standoff_m).isometry();
  const Eigen::Isometry3d T_F_G = scenario.tool.gripper_mount;
  const Eigen::Isometry3d grasp = T_B_A * T_A_G * T_F_G.inverse();  // flange = TCP (no set_tcp)
  const Eigen::Isometry3d pre_grasp =
      grasp * Eigen::Translation3d((T_F_G.linear() * Eigen::Vector3d(0.0, 0.0, -0.10)));
  const geometry::UrPose grasp_pose = geometry::to_ur_pose(grasp);

  // 1. Gripper: activate, pinch mode, open.
  result.phase = "approach";
  const auto write = [&ctrl](const std::array<std::uint16_t, 3>& r) {
    ctrl.gripper().write_output_registers(0, r.data(), static_cast<int>(r.size()));
  };
  write(GripperCommand::activate());
  run.run_until([&] { return ctrl.gripper().activated(); });
  write(GripperCommand::pinch(0, 255, 150));
  run.run_until([&] {
    return ctrl.gripper().mode() == GripperMode::kPinch && ctrl.gripper().activated() &&
           ctrl.gripper().finger_positions()[0] < 1.0;
  });

  // 2. Approach: pre-grasp (joint move), then straight in.
  const robot::urscript::MoveParams approach{1.2, 0.5, 0.0, 0.0};
  const robot::urscript::MoveParams slow{0.5, 0.05, 0.0, 0.0};
  bool ok =
      run.run_program(robot::move_program("drawerbench_pregrasp", geometry::to_ur_pose(pre_grasp),
                                          robot::WaypointMotion::kMovejIk, approach)
                          .render());
  ok = ok && run.run_program(robot::move_program("drawerbench_approach", grasp_pose,
                                                 robot::WaypointMotion::kMovel, slow)
                                 .render());
  run.collect();
  if (ok) {
    // 3. Close on the handle.
    result.phase = "grasp";
    write(GripperCommand::pinch(255, 128, 200));
    ctrl.step(2);
    run.run_until([&] {
      const auto st = ctrl.gripper().input_bytes()[0];
      return (st >> 6) != 0;  // gSTA: fingers stopped (at request or on an object)
    });
    result.grasped = ctrl.cell_state().grasping;
    result.finger_status = ctrl.gripper().object_status();
    result.gripper_status = ctrl.gripper().input_bytes()[0] >> 6;
  }
  if (ok && result.grasped && !run.stopped()) {
    // 4. Open along the (possibly misaligned) direction with the thesis's program.
    result.phase = "open";
    const Eigen::Vector3d axis =
        T_B_A.linear() *
        (Eigen::AngleAxisd(options.misalignment_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) *
         Eigen::Vector3d(-1.0, 0.0, 0.0));
    const int count = std::max(1, static_cast<int>(std::ceil(options.opening_m / options.step_m)));
    std::vector<geometry::T_B_T> waypoints;
    for (int k = 1; k <= count; ++k) {
      const double d = options.opening_m * k / count;
      waypoints.emplace_back(Eigen::Translation3d(d * axis) * grasp);
    }
    const auto ur = planning::to_ur_waypoints(grasp_pose, waypoints);
    robot::OpenCloseProgramOptions po;
    po.name = "drawerbench_open";
    po.use_force_mode = options.force_mode;
    const std::string program =
        robot::open_close_program(ur.opening, {ur.opening.back()}, po).render();
    const Eigen::Vector3d true_axis = -T_B_A.linear().col(0);
    double sum_sq = 0.0;
    std::int64_t n = 0;
    if (ctrl.send_program(program)) {
      ctrl.step(1);
      run.run_until([&] {
        const ControllerState s = ctrl.state();
        const CellSnapshot c = ctrl.cell_state();
        Eigen::Vector3d f(s.actual_tcp_force[0], s.actual_tcp_force[1], s.actual_tcp_force[2]);
        const double lateral = (f - f.dot(true_axis) * true_axis).norm();
        result.peak_lateral_n = std::max(result.peak_lateral_n, lateral);
        sum_sq += lateral * lateral;
        ++n;
        for (const auto& a : c.articulations) {
          if (a.name == name) result.opening_m = std::max(result.opening_m, a.position);
        }
        return !ctrl.program_running();
      });
      result.opened = !run.stopped() && !run.out_of_time();
    }
    result.rms_lateral_n = n > 0 ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0;
    if (result.opened) result.phase = "done";
  }
  run.collect();
  const ControllerState s = ctrl.state();
  result.protective_stop = s.safety_mode == SafetyMode::kProtectiveStop;
  result.stop_reason = ctrl.cell_state().last_protective_stop;
  for (const auto& a : ctrl.cell_state().articulations) {
    if (a.name == name) result.opening_m = std::max(result.opening_m, a.position);
  }
  result.sim_time_s = s.timestamp;
  return result;
}

}  // namespace drawerbench::sim
