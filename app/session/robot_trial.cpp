#include "app/session/robot_trial.hpp"

#include <chrono>
#include <thread>

#include "app/session/ur_ports.hpp"
#include "core/common/input_error.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/kinematics/robot_model.hpp"
#include "core/recording/demonstration.hpp"
#include "core/workflow/trial_setup.hpp"

namespace drawerbench::session {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct RobotTrial::Impl {
  RobotTrialConfig c;
  fs::path folder;
  std::string folder_name;
  TrialHooks hooks;
  const kinematics::RobotModel* robot_model = nullptr;
  Eigen::Isometry3d capture = Eigen::Isometry3d::Identity();
  std::unique_ptr<UrTrialRobot> robot;
  std::unique_ptr<ModbusTrialGripper> gripper;
  NoTrialCamera camera;
  std::unique_ptr<workflow::TrialRunner> runner;
  std::optional<kinematics::Joints> q_now;
  PlanAdjustments adjust;
  std::optional<planning::TrialPlan> plan;
  std::string refusal;
  std::optional<workflow::TrialResult> result;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
};

RobotTrial::RobotTrial(RobotTrialConfig config, fs::path folder, std::string folder_name,
                       TrialHooks hooks)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.c = std::move(config);
  m.folder = std::move(folder);
  m.folder_name = std::move(folder_name);
  m.hooks = std::move(hooks);
  m.robot_model = &kinematics::builtin_robot_model(m.c.robot);  // InputError for another name
  const auto meta = recording::read_demonstration_meta(m.c.demo_dir);
  if (meta.frames.empty()) {
    throw InputError(m.c.demo_dir.string(), "frames", "the demonstration has no frames",
                     "record the demonstration again");
  }
  m.capture = geometry::to_isometry(geometry::UrPose::from_array(meta.frames.front().tcp_pose));
  fs::create_directories(m.folder);
}

RobotTrial::~RobotTrial() {
  impl_->runner.reset();
  impl_->gripper.reset();
  impl_->robot.reset();
}

void RobotTrial::connect() {
  Impl& m = *impl_;
  m.robot = std::make_unique<UrTrialRobot>(m.c.host, m.c.rtde_port, m.c.primary_port);
  m.gripper = std::make_unique<ModbusTrialGripper>(
      m.c.gripper_host.empty() ? m.c.host : m.c.gripper_host, m.c.gripper_port);
  // Where the robot is now: the newest RTDE sample (the runner logs its own from here on).
  for (int i = 0; i < 200 && !m.q_now; ++i) {
    const auto samples = m.robot->take_samples();
    if (!samples.empty()) m.q_now = samples.back().q;
    if (!m.q_now) std::this_thread::sleep_for(10ms);
  }
  if (!m.q_now) throw std::runtime_error("no RTDE data from " + m.c.host + " within 2 s");
  workflow::TrialOptions to =
      trial_options(m.hooks, m.folder, m.c.lateral_limit_n, m.c.axial_limit_n);
  if (!(m.c.waypoint_speed_m_s > 0.0 && m.c.waypoint_speed_m_s <= 0.5)) {
    throw InputError("waypoint speed", "", std::to_string(m.c.waypoint_speed_m_s) + " m/s",
                     "use a speed above 0 and at most 0.5 m/s (thesis: 0.2)");
  }
  to.waypoints.v = m.c.waypoint_speed_m_s;
  to.progress = m.hooks.progress;
  m.runner =
      std::make_unique<workflow::TrialRunner>(*m.robot, *m.gripper, m.camera, *m.robot_model, to);
  m.runner->log_event("connect", "done",
                      "robot at " + m.c.host + " (RTDE " + std::to_string(m.c.rtde_port) +
                          ", primary " + std::to_string(m.c.primary_port) + "), gripper port " +
                          std::to_string(m.c.gripper_port));
  m.runner->log_event("verification", "note",
                      "no camera source connected: open and closed are judged by the TCP's "
                      "travel");
}

void RobotTrial::plan() {
  Impl& m = *impl_;
  if (!m.runner) throw std::logic_error("RobotTrial: plan before connect");
  try {
    if (apply_accepted_hypothesis(m.adjust, m.c.model))
      m.runner->log_event("detect", "done", m.c.model.reason);
  } catch (const std::invalid_argument& e) {
    m.runner->log_event("plan", "refused", e.what());
    throw InputError(m.c.model_source, "accepted_hypothesis", e.what(),
                     "select a drawer or door hypothesis in the Model panel");
  }
  workflow::TrialPlanRequest req;
  req.model = &m.c.model;
  req.calibration = &m.c.calibration;
  req.capture_T_B_T = m.capture;
  req.q_now = m.q_now;
  req.options.opening_m = m.adjust.opening_m;
  req.options.step_m = m.adjust.step_m;
  req.options.door_opening_rad = m.adjust.door_opening_rad;
  req.options.door_step_rad = m.adjust.door_step_rad;
  planning::TrialPlan plan;
  try {
    plan = workflow::plan_from_model(*m.robot_model, req, m.c.model_source, m.c.calibration_source);
  } catch (const InputError& e) {
    m.runner->log_event("plan", "refused", e.what());
    throw;  // the input is wrong (calibration, model): the caller reports it as such
  }
  if (!plan.feasible) m.refusal = plan.failure + " at " + plan.failed_pose;
  m.runner->log_event("plan", plan.feasible ? "done" : "refused", m.refusal);
  m.plan = std::move(plan);
}

void RobotTrial::execute() {
  Impl& m = *impl_;
  if (!m.plan) throw std::logic_error("RobotTrial: execute before plan");
  workflow::TrialResult r;
  if (m.plan->feasible)
    r = m.runner->run(*m.plan, m.c.model, m.c.calibration.hand_eye->T_T_C, m.capture);
  m.result = r;
}

nlohmann::json RobotTrial::finish(workflow::Workspace& ws) {
  Impl& m = *impl_;
  if (!m.result) throw std::logic_error("RobotTrial: finish before execute");
  const workflow::TrialResult& r = *m.result;
  const std::string comment = m.plan->feasible ? r.comment : "robot protection: " + m.refusal;
  workflow::Workspace::TrialRow row;
  row.created_utc = calibration::utc_now_iso8601();
  row.folder = m.folder_name;
  row.scenario = "robot " + m.c.host;
  // The detection phase on a robot: a confident drawer or door that could be planned on (no
  // ground truth to compare with; the operator judges the 3D view).
  row.detection = (m.c.model.cls == vision::ArticulationClass::kDrawer ||
                   m.c.model.cls == vision::ArticulationClass::kDoor) &&
                  m.c.model.confidence >= 0.5;
  row.robot_protection = m.plan->feasible && !r.protective_stop;
  row.open_close = r.completed && r.opened && r.closed;
  row.opening_m = r.opening_achieved_m;
  row.peak_lateral_n = r.peak_lateral_n;
  row.rms_lateral_n = r.rms_lateral_n;
  row.duration_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - m.t0).count();
  row.comment = comment;
  ws.add_trial(row);
  return {{"feasible", m.plan->feasible},
          {"completed", r.completed},
          {"phases",
           {{"detection", row.detection},
            {"robot_protection", row.robot_protection},
            {"open_close", row.open_close}}},
          {"success", row.detection && row.robot_protection && row.open_close},
          {"failed_step", r.failed_step},
          {"comment", comment},
          {"door", m.plan->door.has_value()},
          {"opening_planned_m", m.plan->opening_m},
          {"opening_achieved_m", r.opening_achieved_m},
          {"opening_seen_m", r.opening_seen_m},
          {"opening_planned_rad", m.plan->opening_rad},
          {"opening_achieved_rad", r.opening_achieved_rad},
          {"peak_lateral_n", r.peak_lateral_n},
          {"rms_lateral_n", r.rms_lateral_n},
          {"peak_axial_n", r.peak_axial_n},
          {"force_log", (m.folder / "force.csv").string()},
          {"events", (m.folder / "events.jsonl").string()},
          {"scripts", (m.folder / "script.urscript").string()},
          {"trial_folder", m.folder.string()},
          {"seconds", row.duration_s}};
}

void RobotTrial::set_plan_adjustments(const PlanAdjustments& a) { impl_->adjust = a; }
const std::optional<planning::TrialPlan>& RobotTrial::trial_plan() const { return impl_->plan; }
const std::string& RobotTrial::plan_refusal() const { return impl_->refusal; }
const std::optional<workflow::TrialResult>& RobotTrial::result() const { return impl_->result; }
Eigen::Isometry3d RobotTrial::capture_T_B_T() const { return impl_->capture; }
const kinematics::RobotModel& RobotTrial::robot_model() const { return *impl_->robot_model; }
std::optional<kinematics::Joints> RobotTrial::q_now() const { return impl_->q_now; }

}  // namespace drawerbench::session
