#include "app/session/simulated_trial.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iterator>
#include <sstream>
#include <thread>

#include "app/session/sim_cell.hpp"
#include "app/session/ur_ports.hpp"
#include "core/common/file_io.hpp"
#include "core/common/input_error.hpp"
#include "core/common/text.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/planning/viewpoint.hpp"
#include "core/vision/evaluation.hpp"
#include "core/vision/model_json.hpp"
#include "core/workflow/second_look.hpp"
#include "core/workflow/trial_setup.hpp"

namespace drawerbench::session {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::vector<std::string>& simulated_faults() {
  static const std::vector<std::string> faults = {
      "none", "grasp-miss", "stuck", "connection-drop", "frame-loss", "gripper-fault"};
  return faults;
}

std::string simulated_fault_list() {
  const auto& faults = simulated_faults();
  std::string list;
  for (std::size_t i = 0; i < faults.size(); ++i) {
    list += (i == 0 ? "" : i + 1 == faults.size() ? " or " : ", ") + faults[i];
  }
  return list;
}

void check_simulated_fault(const std::string& fault, const std::string& field) {
  const auto& faults = simulated_faults();
  if (std::find(faults.begin(), faults.end(), fault) == faults.end()) {
    throw InputError(field, "", "\"" + fault + "\"", "use " + simulated_fault_list());
  }
}

namespace {

// The recordings and models of the looks after the first.
constexpr const char* kLookFolders[] = {"second-look", "third-look"};
constexpr const char* kLookOrdinals[] = {"second", "third"};

std::string detection_note(const vision::DetectionResult& model, double centre_error_m,
                           const std::string& off) {
  std::ostringstream s;
  s << vision::to_string(model.cls) << " with confidence " << std::setprecision(2)
    << model.confidence << ", front centre " << std::setprecision(3) << centre_error_m * 1000.0
    << " mm from the truth";
  if (!off.empty()) s << " (" << off << ")";
  if (model.cls == vision::ArticulationClass::kUnknown) s << " (" << model.reason << ")";
  return s.str();
}

}  // namespace

struct SimulatedTrial::Impl {
  SimulatedTrialConfig c;
  sim::Scenario scenario;  // the cell as run (faults applied, the robot at its capture pose)
  calibration::CalibrationFile cal;
  double cal_et = 0.0, cal_er = 0.0;
  fs::path folder;
  std::string folder_name;
  TrialHooks hooks;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();

  std::unique_ptr<SimCellServers> cell;
  std::unique_ptr<UrTrialRobot> robot;
  std::unique_ptr<ModbusTrialGripper> gripper;
  std::unique_ptr<SimTrialCamera> camera;
  std::unique_ptr<workflow::TrialRunner> runner;
  std::thread dropper;

  std::string truth_text;
  std::string demo_sub = "demo";  // the recording the model acted on came from
  std::optional<vision::DetectionResult> model;
  recording::CameraIntrinsics intrinsics;
  std::optional<Eigen::Vector3d> up_C;
  bool looked = false;
  int looks = 0;                                  // after the first
  std::optional<kinematics::Joints> looked_from;  // the joints before the last look's move
  std::string second_look_reason, second_look_outcome;
  Eigen::Isometry3d capture = Eigen::Isometry3d::Identity();
  bool detection_ok = false;
  double centre_error = 0.0;
  std::string detection_off;  // what was off when the class was right: "width 24 mm", ...
  PlanAdjustments adjust;
  std::optional<planning::TrialPlan> plan;
  std::string plan_refusal;
  std::optional<workflow::TrialResult> result;

  void need(bool ok, const char* step) const {
    if (!ok) throw std::logic_error(std::string("SimulatedTrial: ") + step + " out of order");
  }
  void judge_detection();  // detection_ok and centre_error of `model` against the truth
  // The detector on folder/sub, with the recording's capture pose and the base's up in its
  // camera frame (the camera's pinhole is kept in `intrinsics`).
  struct Look {
    vision::DetectionResult model;
    Eigen::Isometry3d capture = Eigen::Isometry3d::Identity();
    std::optional<Eigen::Vector3d> up_C;
  };
  Look run_detector(const std::string& sub);
};

SimulatedTrial::SimulatedTrial(SimulatedTrialConfig config, calibration::CalibrationFile cal,
                               double cal_et, double cal_er, fs::path folder,
                               std::string folder_name, TrialHooks hooks)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.c = std::move(config);
  m.cal = std::move(cal);
  m.cal_et = cal_et;
  m.cal_er = cal_er;
  m.folder = std::move(folder);
  m.folder_name = std::move(folder_name);
  m.hooks = std::move(hooks);
  check_simulated_fault(m.c.fault, "fault");
  m.scenario = m.c.scenario;
  if (m.c.demo.q)
    m.scenario.initial_q = m.c.demo.q;
  else if (m.scenario.recording_q)
    m.scenario.initial_q = m.scenario.recording_q;
  if (m.c.fault == "stuck") {
    for (auto& cab : m.scenario.cabinets) {
      for (auto& dr : cab.drawers) {
        if (m.c.demo.part.empty() || cab.name + "/" + dr.name == m.c.demo.part)
          dr.coulomb_friction_n = 400.0;
      }
      for (auto& door : cab.doors) {
        if (cab.name + "/" + door.name == m.c.demo.part) door.coulomb_friction_nm = 150.0;
      }
    }
  }
  m.cal.tcp_to_gripper =
      m.c.tcp_to_gripper
          ? calibration::CalibrationFile::TcpToGripper{*m.c.tcp_to_gripper, "entered"}
          : calibration::CalibrationFile::TcpToGripper{m.scenario.tool.gripper_mount, "measured"};
  fs::create_directories(m.folder);
  calibration::write_calibration(m.cal, m.folder / "calibration.json");
}

SimulatedTrial::~SimulatedTrial() {
  if (impl_->dropper.joinable()) impl_->dropper.join();
  // The ports before the servers they talk to.
  impl_->runner.reset();
  impl_->camera.reset();
  impl_->gripper.reset();
  impl_->robot.reset();
  impl_->cell.reset();
}

void SimulatedTrial::start_cell() {
  Impl& m = *impl_;
  m.need(!m.cell, "start_cell");
  m.cell = std::make_unique<SimCellServers>(m.scenario, m.c.speedup, true);
  m.robot = std::make_unique<UrTrialRobot>("127.0.0.1", m.cell->rtde->port(),
                                           m.cell->primary->primary_port());
  m.gripper = std::make_unique<ModbusTrialGripper>("127.0.0.1", m.cell->gripper->port());
  // The gripper's activation fault (gFLT 0x0D): it reports it and never moves.
  if (m.c.fault == "gripper-fault") m.cell->controller->gripper().inject_fault(0x0D);
  m.camera = std::make_unique<SimTrialCamera>(m.scenario, *m.cell->controller,
                                              static_cast<std::uint64_t>(m.c.seed) * 31 + 7,
                                              m.c.fault == "frame-loss");
  workflow::TrialOptions to =
      trial_options(m.hooks, m.folder, m.c.lateral_limit_n, m.c.axial_limit_n);
  if (!(m.c.waypoint_speed_m_s > 0.0 && m.c.waypoint_speed_m_s <= 0.5)) {
    throw InputError("waypoint speed", "", std::to_string(m.c.waypoint_speed_m_s) + " m/s",
                     "use a speed above 0 and at most 0.5 m/s (thesis: 0.2)");
  }
  to.waypoints.v = m.c.waypoint_speed_m_s;
  to.progress = [this](const std::string& s) {
    Impl& mm = *impl_;
    if (mm.hooks.progress) mm.hooks.progress(s);
    if (mm.c.fault == "connection-drop" && s == "open: started" && !mm.dropper.joinable()) {
      mm.dropper = std::thread([&mm] {
        std::this_thread::sleep_for(500ms);
        mm.cell->rtde->stop();
        mm.cell->primary->stop();
      });
    }
  };
  m.runner = std::make_unique<workflow::TrialRunner>(*m.robot, *m.gripper, *m.camera,
                                                     m.scenario.robot, to);
  m.runner->log_event("calibration", "done",
                      "T_T_C error " + std::to_string(m.cal_et * 1000.0) + " mm, " +
                          std::to_string(m.cal_er) + " deg");
  m.runner->log_event("capture pose", "done", "robot at the recording pose");
}

void SimulatedTrial::record() {
  Impl& m = *impl_;
  m.need(m.runner && m.truth_text.empty(), "record");
  m.runner->log_event("record demonstration", "started", m.c.demo.part);
  m.truth_text = sim::write_demonstration(m.scenario, m.c.demo, m.folder / "demo");
  m.runner->log_event("record demonstration", "done", std::to_string(m.c.demo.frames) + " frames");
}

// Detection is right when the class is the true one and the front is where it is.
void SimulatedTrial::Impl::judge_detection() {
  Impl& m = *this;
  const auto truth = nlohmann::json::parse(m.truth_text);
  Eigen::Matrix4d T_true = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 4; ++r) {
    for (int col = 0; col < 4; ++col) T_true(r, col) = truth["T_C_A"][r][col].get<double>();
  }
  const vision::DetectionResult& found = *m.model;
  m.centre_error = (found.T_C_A.block<3, 1>(0, 3) - T_true.block<3, 1>(0, 3)).norm();
  // The detection benchmark's criterion (docs/benchmarks.md): the class, the grasp point's
  // height and depth within 1 cm, the opening axis within 3 degrees, width and height within
  // 2 cm; and confident enough to act on.
  const vision::EvaluationThresholds limits;
  const vision::SampleErrors e = vision::compare_detection(
      found, vision::read_ground_truth(m.folder / m.demo_sub / "ground_truth.json"), limits);
  m.detection_ok = e.success && found.confidence >= limits.confident;
  m.detection_off.clear();
  if (e.class_correct && !m.detection_ok) {
    std::vector<std::string> off;
    const auto by = [](const char* what, double v, double unit, const char* name) {
      return std::string(what) + " off by " + std::to_string(std::lround(std::abs(v) * unit)) +
             " " + name;
    };
    if (std::abs(e.handle_height_error_m) > limits.handle_height_m)
      off.push_back(by("grasp height", e.handle_height_error_m, 1000.0, "mm"));
    if (std::abs(e.handle_depth_error_m) > limits.handle_depth_m)
      off.push_back(by("grasp depth", e.handle_depth_error_m, 1000.0, "mm"));
    if (e.axis_error_deg > limits.axis_deg) off.push_back(by("axis", e.axis_error_deg, 1.0, "deg"));
    if (e.width_error_m > limits.size_m) off.push_back(by("width", e.width_error_m, 1000.0, "mm"));
    if (e.height_error_m > limits.size_m)
      off.push_back(by("height", e.height_error_m, 1000.0, "mm"));
    if (found.confidence < limits.confident) off.push_back("not confident enough to act on");
    for (const auto& o : off) m.detection_off += (m.detection_off.empty() ? "" : ", ") + o;
  }
}

SimulatedTrial::Impl::Look SimulatedTrial::Impl::run_detector(const std::string& sub) {
  const vision::DepthSequence seq = vision::load_depth_sequence(folder / sub);
  vision::DetectorOptions dopt;
  Look look;
  look.capture = geometry::to_isometry(geometry::UrPose::from_array(seq.tcp_poses.front()));
  dopt.up_in_camera =
      (look.capture * cal.hand_eye->T_T_C).linear().transpose() * Eigen::Vector3d::UnitZ();
  look.up_C = dopt.up_in_camera;
  intrinsics = seq.intrinsics;
  look.model = vision::detect(seq, dopt);
  if (c.fault == "grasp-miss" && look.model.handle_C) {
    // The detected handle 3 cm lower than it is (along the front's z_A, "up").
    *look.model.handle_C -= Eigen::Isometry3d(look.model.T_C_A).linear().col(2) * 0.03;
  }
  return look;
}

void SimulatedTrial::detect() {
  Impl& m = *impl_;
  m.need(!m.truth_text.empty() && !m.model, "detect");
  Impl::Look look = m.run_detector("demo");
  write_file_atomically(m.folder / "model.json", vision::model_to_json(look.model).dump(2) + "\n");
  m.model = std::move(look.model);
  m.capture = look.capture;
  m.up_C = look.up_C;
  m.judge_detection();
  m.runner->log_event("detect", m.detection_ok ? "done" : "failed",
                      vision::to_string(m.model->cls) + ", confidence " +
                          std::to_string(m.model->confidence) + ", front centre " +
                          std::to_string(m.centre_error * 1000.0) + " mm from the truth");
}

bool SimulatedTrial::look_again() {
  Impl& m = *impl_;
  m.need(m.model && !m.plan, "look_again");
  if (!m.c.second_look || m.looked) return false;
  // Each look's target comes from the latest detection (the model, or for "unknown" its
  // plausible fronts by score); a front looked at already (centre within 10 cm, normal within
  // 20 deg) is not looked at again, and when a view of one is not feasible the next is tried.
  struct Seen {
    Eigen::Vector3d centre_B, normal_B;
  };
  std::vector<Seen> seen;
  // "again" for the second look, "a third time" for the third.
  const auto again_words = [](int k) {
    return k == 0 ? std::string("again") : "a " + std::string(kLookOrdinals[k]) + " time";
  };
  Impl::Look latest{*m.model, m.capture, m.up_C};
  const int looks = std::clamp(m.c.max_looks, 0, static_cast<int>(std::size(kLookFolders)));
  for (int k = 0; k < looks; ++k) {
    const std::vector<workflow::SecondLookTarget> targets =
        workflow::second_look_targets(latest.model, m.intrinsics, latest.up_C);
    if (targets.empty()) break;
    const sim::ControllerState st = m.cell->controller->state();
    const workflow::SecondLookTarget* target = nullptr;
    planning::ViewpointPlan view;
    std::string refusals;
    Seen at;
    for (const workflow::SecondLookTarget& t : targets) {
      planning::ViewpointRequest vr;
      vr.T_T_C = m.cal.hand_eye->T_T_C;
      vr.T_B_A = latest.capture * vr.T_T_C * t.T_C_A;
      const Seen here{vr.T_B_A.translation(), vr.T_B_A.linear().col(0)};
      const bool again = std::any_of(seen.begin(), seen.end(), [&](const Seen& s) {
        return (s.centre_B - here.centre_B).norm() < 0.10 &&
               s.normal_B.dot(here.normal_B) > std::cos(20.0 * M_PI / 180.0);
      });
      if (again) continue;
      // A front sized below 10 cm (a detection gone wrong) is viewed as if it were 10 cm.
      vr.width_m = std::max(t.width_m, 0.10);
      vr.height_m = std::max(t.height_m, 0.10);
      vr.door = t.door;
      vr.travel_m = t.travel_m;
      vr.image_width = m.intrinsics.width;
      vr.image_height = m.intrinsics.height;
      vr.fx = m.intrinsics.fx;
      vr.fy = m.intrinsics.fy;
      planning::ViewpointPlan v;
      try {
        v = planning::plan_viewpoint(m.scenario.robot, vr, {}, st.actual_q);
      } catch (const std::invalid_argument& e) {
        v.failure = e.what();
      }
      if (v.feasible) {
        target = &t;
        view = std::move(v);
        at = here;
        break;
      }
      refusals += (refusals.empty() ? "" : "; ") + v.failure;
      m.runner->log_event("look again", "refused", t.why + "; " + v.failure);
    }
    if (target == nullptr) {
      if (!refusals.empty()) {
        if (k == 0) m.second_look_reason = targets.front().why;
        m.second_look_outcome +=
            std::string(k == 0 ? "" : "; ") + "not looked " + again_words(k) + ": " + refusals;
      }
      break;
    }
    m.second_look_reason += (k == 0 ? "" : "; then ") + target->why;
    m.runner->log_event("look again", "planned",
                        target->why + "; camera " + fixed(view.distance_m, 2) +
                            " m in front, pan " + std::to_string(std::lround(view.pan_deg)) +
                            " deg, tilt " + std::to_string(std::lround(view.tilt_deg)) + " deg");
    m.looked = true;
    ++m.looks;
    seen.push_back(at);
    const std::string failed = m.runner->move_joints(workflow::TrialStep::kLookAgain, view.q);
    if (!failed.empty()) {
      m.second_look_outcome += std::string(k == 0 ? "" : "; ") + "the move to look " +
                               again_words(k) + " failed: " + failed;
      break;
    }
    // The move back from here to where it started is the move checked on the way here.
    m.looked_from = st.actual_q;
    const std::string sub = kLookFolders[k];
    sim::DemoOptions d = m.c.demo;
    d.q = m.cell->controller->state().actual_q;
    m.runner->log_event("record demonstration", "started",
                        std::string(kLookOrdinals[k]) + " look, " + d.part);
    const std::string truth = sim::write_demonstration(m.scenario, d, m.folder / sub);
    m.runner->log_event("record demonstration", "done", std::to_string(d.frames) + " frames");
    Impl::Look found = m.run_detector(sub);
    if (k == 0) {
      write_file_atomically(m.folder / "model-first-look.json",
                            vision::model_to_json(*m.model).dump(2) + "\n");
    }
    write_file_atomically(m.folder / ("model-" + std::string(kLookOrdinals[k]) + "-look.json"),
                          vision::model_to_json(found.model).dump(2) + "\n");
    const bool take = workflow::prefer_second_look(*m.model, found.model);
    const std::string said =
        vision::to_string(found.model.cls) + ", confidence " + fixed(found.model.confidence, 2);
    const std::string looked = "looked " + again_words(k) + ": ";
    if (take) {
      write_file_atomically(m.folder / "model.json",
                            vision::model_to_json(found.model).dump(2) + "\n");
      m.model = found.model;
      m.capture = found.capture;
      m.up_C = found.up_C;
      m.truth_text = truth;
      m.demo_sub = sub;
      m.judge_detection();
    }
    m.second_look_outcome +=
        std::string(k == 0 ? "" : "; ") + looked + said +
        (take ? " (acted on)"
              : (m.demo_sub == "demo" ? " (the first look kept)" : " (the second look kept)"));
    m.runner->log_event("detect", m.detection_ok ? "done" : "failed",
                        m.second_look_outcome + "; front centre " +
                            fixed(m.centre_error * 1000.0, 1) + " mm from the truth");
    // Confident now: no further look.
    if ((m.model->cls == vision::ArticulationClass::kDrawer ||
         m.model->cls == vision::ArticulationClass::kDoor) &&
        m.model->confidence >= workflow::SecondLookOptions{}.min_confidence) {
      break;
    }
    latest = std::move(found);
  }
  return m.looked;
}

void SimulatedTrial::plan() {
  Impl& m = *impl_;
  m.need(m.model && !m.plan, "plan");
  planning::TrialPlan plan;
  try {
    if (apply_accepted_hypothesis(m.adjust, *m.model)) {
      // The trial's evidence is the model planned for; detection is judged on it.
      write_file_atomically(m.folder / "model.json",
                            vision::model_to_json(*m.model).dump(2) + "\n");
      m.judge_detection();
      m.runner->log_event("detect", m.detection_ok ? "done" : "failed", m.model->reason);
    }
  } catch (const std::invalid_argument& e) {
    m.plan_refusal = e.what();
    m.runner->log_event("plan", "refused", m.plan_refusal);
    m.plan = std::move(plan);
    return;
  }
  if (m.model->cls == vision::ArticulationClass::kDrawer ||
      m.model->cls == vision::ArticulationClass::kDoor) {
    workflow::TrialPlanRequest req;
    req.model = &*m.model;
    req.calibration = &m.cal;
    req.capture_T_B_T = m.capture;
    req.q_now = m.cell->controller->state().actual_q;
    req.options.opening_m = m.adjust.opening_m;
    req.options.step_m = m.adjust.step_m;
    req.options.door_opening_rad = m.adjust.door_opening_rad;
    req.options.door_step_rad = m.adjust.door_step_rad;
    try {
      plan = workflow::plan_from_model(m.scenario.robot, req, (m.folder / "model.json").string(),
                                       (m.folder / "calibration.json").string());
      if (!plan.feasible && m.looked_from) {
        // No arm configuration works from where the second look left the robot; one may from
        // where it came from (the joint move back is the one checked on the way there).
        workflow::TrialPlanRequest back = req;
        back.q_now = *m.looked_from;
        planning::TrialPlan from_back =
            workflow::plan_from_model(m.scenario.robot, back, (m.folder / "model.json").string(),
                                      (m.folder / "calibration.json").string());
        if (from_back.feasible) {
          m.runner->log_event("plan", "note",
                              "not feasible from the second look's pose (" + plan.failure + " at " +
                                  plan.failed_pose +
                                  "); feasible from the pose before it: moving back");
          const std::string failed =
              m.runner->move_joints(workflow::TrialStep::kLookAgain, *m.looked_from);
          if (failed.empty()) plan = std::move(from_back);
        }
      }
    } catch (const InputError& e) {
      m.plan_refusal = e.problem();
    }
    if (!plan.feasible && m.plan_refusal.empty())
      m.plan_refusal = plan.failure + " at " + plan.failed_pose;
  } else {
    m.plan_refusal = "no drawer or door to plan for: " + m.model->reason;
  }
  m.runner->log_event("plan", plan.feasible ? "done" : "refused", m.plan_refusal);
  m.plan = std::move(plan);
}

void SimulatedTrial::execute() {
  Impl& m = *impl_;
  m.need(m.plan && !m.result, "execute");
  workflow::TrialResult result;
  if (m.plan->feasible) {
    result = m.runner->run(*m.plan, *m.model, m.cal.hand_eye->T_T_C, m.capture);
    if (result.protective_stop) {
      // What the simulated controller saw (a real controller says it on the pendant).
      m.runner->log_event(
          "simulator", "note",
          "protective stop: " + m.cell->controller->cell_state().last_protective_stop);
    }
  }
  if (m.dropper.joinable()) m.dropper.join();
  m.result = result;
}

nlohmann::json SimulatedTrial::finish(workflow::Workspace& ws) {
  Impl& m = *impl_;
  m.need(m.result.has_value(), "finish");
  const planning::TrialPlan& plan = *m.plan;
  const workflow::TrialResult& result = *m.result;
  const bool protection_ok = plan.feasible && !result.protective_stop;
  const bool open_close_ok = result.completed && result.opened && result.closed;
  const bool success = m.detection_ok && protection_ok && open_close_ok;
  std::string comment = !plan.feasible ? "robot protection: " + m.plan_refusal : result.comment;
  if (!m.detection_ok)
    comment =
        "detection: " + detection_note(*m.model, m.centre_error, m.detection_off) + "; " + comment;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - m.t0).count() +
      m.c.calibration_s;

  workflow::Workspace::TrialRow row;
  row.created_utc = calibration::utc_now_iso8601();
  row.folder = m.folder_name;
  row.scenario = m.c.scenario_name;
  row.seed = m.c.seed;
  row.detection = m.detection_ok;
  row.robot_protection = protection_ok;
  row.open_close = open_close_ok;
  row.opening_m = result.opening_achieved_m;
  row.peak_lateral_n = result.peak_lateral_n;
  row.rms_lateral_n = result.rms_lateral_n;
  row.duration_s = seconds;
  row.comment = comment;
  ws.add_trial(row);

  return {{"fault", m.c.fault},
          {"phases",
           {{"detection", m.detection_ok},
            {"robot_protection", protection_ok},
            {"open_close", open_close_ok}}},
          {"success", success},
          {"comment", comment},
          {"peak_lateral_n", result.peak_lateral_n},
          {"rms_lateral_n", result.rms_lateral_n},
          {"peak_axial_n", result.peak_axial_n},
          {"opening_planned_m", plan.opening_m},
          {"opening_achieved_m", result.opening_achieved_m},
          {"opening_seen_m", result.opening_seen_m},
          {"closed_seen_m", result.closed_seen_m},
          {"door", plan.door.has_value()},
          {"opening_planned_rad", plan.opening_rad},
          {"opening_achieved_rad", result.opening_achieved_rad},
          {"opening_seen_rad", result.opening_seen_rad},
          {"closed_seen_rad", result.closed_seen_rad},
          {"failed_step", result.failed_step},
          {"calibration", {{"error_translation_m", m.cal_et}, {"error_rotation_deg", m.cal_er}}},
          {"detection",
           {{"class", vision::to_string(m.model->cls)},
            {"confidence", m.model->confidence},
            {"centre_error_m", m.centre_error}}},
          {"second_look",
           {{"looked", m.looked},
            {"acted_on", m.demo_sub != "demo"},
            {"looks", m.looks},
            {"reason", m.second_look_reason},
            {"outcome", m.second_look_outcome}}},
          {"force_log", (m.folder / "force.csv").string()},
          {"events", (m.folder / "events.jsonl").string()},
          {"scripts", (m.folder / "script.urscript").string()},
          {"trial_folder", m.folder.string()},
          {"seconds", seconds}};
}

void SimulatedTrial::set_plan_adjustments(const PlanAdjustments& a) { impl_->adjust = a; }
const sim::Scenario& SimulatedTrial::scenario() const { return impl_->scenario; }
const calibration::CalibrationFile& SimulatedTrial::calibration() const { return impl_->cal; }
const sim::SimController* SimulatedTrial::controller() const {
  return impl_->cell ? impl_->cell->controller.get() : nullptr;
}
fs::path SimulatedTrial::folder() const { return impl_->folder; }
fs::path SimulatedTrial::demo_dir() const { return impl_->folder / impl_->demo_sub; }
const std::string& SimulatedTrial::second_look_reason() const { return impl_->second_look_reason; }
const std::string& SimulatedTrial::second_look_outcome() const {
  return impl_->second_look_outcome;
}
bool SimulatedTrial::recorded() const { return !impl_->truth_text.empty(); }
const std::optional<vision::DetectionResult>& SimulatedTrial::model() const { return impl_->model; }
bool SimulatedTrial::detection_ok() const { return impl_->detection_ok; }
double SimulatedTrial::centre_error_m() const { return impl_->centre_error; }
const std::optional<planning::TrialPlan>& SimulatedTrial::trial_plan() const { return impl_->plan; }
const std::string& SimulatedTrial::plan_refusal() const { return impl_->plan_refusal; }
const std::optional<workflow::TrialResult>& SimulatedTrial::result() const { return impl_->result; }
Eigen::Isometry3d SimulatedTrial::capture_T_B_T() const { return impl_->capture; }

}  // namespace drawerbench::session
