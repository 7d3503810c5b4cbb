// drawerctl demo: the main job on the embedded simulator. The cell is started in-process and
// driven through the same clients a real UR uses (RTDE, primary interface, the gripper's Modbus
// TCP): calibrate, record a simulated human demonstration through the robot's camera, detect,
// plan, execute with force control, verify, and report the thesis's three phases.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "app/drawerctl/cli_args.hpp"
#include "app/drawerctl/commands.hpp"
#include "app/drawerctl/sim_session.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/common/file_io.hpp"
#include "core/common/input_error.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/recording/demonstration.hpp"
#include "core/robot/primary_client.hpp"
#include "core/robot/robotiq_gripper_client.hpp"
#include "core/robot/rtde_client.hpp"
#include "core/sim/dataset.hpp"
#include "core/sim/sim_camera.hpp"
#include "core/vision/detector.hpp"
#include "core/vision/model_json.hpp"
#include "core/workflow/trial_runner.hpp"
#include "core/workflow/trial_setup.hpp"
#include "core/workflow/workspace.hpp"

namespace drawerbench::cli {

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// ---------------------------------------------------------------- adapters

class UrTrialRobot : public workflow::TrialRobot {
 public:
  UrTrialRobot(const std::string& host, std::uint16_t rtde_port, std::uint16_t primary_port) {
    robot::RtdeClientOptions ro;
    ro.host = host;
    ro.port = rtde_port;
    ro.buffer_capacity = 20000;
    rtde_ = std::make_unique<robot::RtdeClient>(ro);
    rtde_->connect();
    out_ = rtde_->setup_outputs({"timestamp", "actual_q", "actual_TCP_pose", "actual_TCP_force",
                                 "safety_mode", "output_int_register_24"});
    in_ = rtde_->setup_inputs({"input_int_register_24"});
    rtde_->send(in_, {std::int32_t{0}});
    rtde_->start();
    robot::PrimaryClientOptions po;
    po.host = host;
    po.port = primary_port;
    primary_ = std::make_unique<robot::PrimaryClient>(po);
    primary_->connect();
  }
  std::vector<workflow::RobotSample> take_samples() override {
    std::vector<workflow::RobotSample> out;
    for (const auto& p : rtde_->take_all()) {
      workflow::RobotSample s;
      s.timestamp_s = p.get<double>(out_, "timestamp");
      s.host_time_s = p.host_time_s;
      const auto& q = p.get<std::array<double, 6>>(out_, "actual_q");
      for (std::size_t i = 0; i < 6; ++i) s.q[i] = q[i];
      s.T_B_T = geometry::to_isometry(
          geometry::UrPose::from_array(p.get<std::array<double, 6>>(out_, "actual_TCP_pose")));
      s.tcp_force = p.get<std::array<double, 6>>(out_, "actual_TCP_force");
      s.safety_mode = p.get<std::int32_t>(out_, "safety_mode");
      s.output_register = p.get<std::int32_t>(out_, "output_int_register_24");
      out.push_back(s);
    }
    if (!rtde_->connected()) lost_ = true;
    return out;
  }
  void send_program(const std::string& script) override { primary_->send_script(script); }
  std::vector<std::string> take_errors() override {
    std::vector<std::string> errors;
    for (const auto& e : primary_->take_events()) {
      if (e.kind == robot::PrimaryEvent::Kind::kRuntimeException)
        errors.push_back("program error: " + e.text);
    }
    if (lost_ || !primary_->connected()) {
      errors.push_back("lost the connection to the robot; every sample so far is in the force log");
    }
    return errors;
  }
  void set_input_register(int value) override { rtde_->send(in_, {std::int32_t{value}}); }
  void stop() override {
    try {
      primary_->send_script("def drawerbench_stop():\n  end_force_mode()\n  stopj(4)\nend\n");
    } catch (const std::exception&) {
      // The connection is gone; the controller stops a program whose client vanished anyway.
    }
  }

 private:
  std::unique_ptr<robot::RtdeClient> rtde_;
  robot::OutputRecipe out_;
  robot::InputRecipe in_;
  std::unique_ptr<robot::PrimaryClient> primary_;
  bool lost_ = false;
};

class ModbusTrialGripper : public workflow::TrialGripper {
 public:
  ModbusTrialGripper(const std::string& host, std::uint16_t port) {
    robot::RobotiqGripperClientOptions o;
    o.host = host;
    o.port = port;
    client_ = std::make_unique<robot::RobotiqGripperClient>(o);
    client_->connect();
  }
  void activate() override {
    client_->activate();
    client_->set_mode(robot::GraspMode::kPinch);
  }
  void open() override {
    client_->open(255, 150);
    last_ = client_->wait_until_stopped();
  }
  void close() override {
    client_->close(128, 200);  // as the thesis: moderate speed, firm force
    last_ = client_->wait_until_stopped();
  }
  workflow::GripStatus status() override {
    workflow::GripStatus s;
    for (bool f : last_.stopped_on_object) s.fingers_on_object += f ? 1 : 0;
    const robot::GripperStatus now = client_->status();
    s.moving = now.motion_status == 0;
    if (now.fault != 0 && now.fault != 0x05 && now.fault != 0x06) s.fault = now.describe();
    return s;
  }

 private:
  std::unique_ptr<robot::RobotiqGripperClient> client_;
  robot::GripResult last_;
};

// The simulated wrist camera: renders the cell as it is now (drawer positions from the
// controller) from where the robot's camera really is.
class SimTrialCamera : public workflow::TrialCamera {
 public:
  SimTrialCamera(const sim::Scenario& scenario, const sim::SimController& controller,
                 std::uint64_t seed, bool lose_frames)
      : scenario_(scenario),
        controller_(controller),
        cell_(scenario),
        rng_(seed),
        lose_frames_(lose_frames) {}
  std::optional<vision::DepthSequence> frame() override {
    if (lose_frames_) return std::nullopt;
    const sim::ControllerState st = controller_.state();
    for (const auto& a : controller_.cell_state().articulations)
      cell_.set_articulation_position(a.name, a.position);
    sim::SimCamera camera;
    camera.set_scene(cell_);
    const Eigen::Isometry3d T_B_C =
        kinematics::forward_kinematics(scenario_.robot, st.actual_q) * scenario_.tool.camera_mount;
    const auto f = camera.capture(T_B_C, rng_);
    if (!f) return std::nullopt;
    vision::DepthSequence seq;
    const auto& k = camera.options().intrinsics;
    seq.intrinsics = {k.width, k.height, k.fx, k.fy, k.cx, k.cy};
    std::vector<float> depth(f->depth.size());
    for (std::size_t i = 0; i < depth.size(); ++i) {
      depth[i] =
          f->depth[i] == 0 ? std::nanf("") : static_cast<float>(f->depth[i] * f->depth_scale_m);
    }
    seq.depth_m.push_back(std::move(depth));
    seq.tcp_poses.push_back(st.actual_tcp_pose.to_array());
    seq.timestamps_s.push_back(st.timestamp);
    return seq;
  }

 private:
  const sim::Scenario& scenario_;
  const sim::SimController& controller_;
  sim::SimCell cell_;
  std::mt19937_64 rng_;
  bool lose_frames_ = false;
};

// ---------------------------------------------------------------- the demo

std::string runner_detection_note(const vision::DetectionResult& model, double centre_error_m) {
  std::ostringstream s;
  s << vision::to_string(model.cls) << " with confidence " << std::setprecision(2)
    << model.confidence << ", front centre " << std::setprecision(3) << centre_error_m * 1000.0
    << " mm from the truth";
  if (model.cls == vision::ArticulationClass::kUnknown) s << " (" << model.reason << ")";
  return s.str();
}

struct DemoOptions {
  std::int64_t seed = 1;
  std::string scenario = "thesis_two_drawers";
  std::string part = "cabinet/lower";
  double speedup = 5.0;
  std::string workspace = "drawerbench-demo";
  bool step = false;
  bool json = false;
  // Injected faults (safety tests and training): none, grasp-miss (the detected handle 3 cm too
  // low), stuck (the drawer's friction 400 N), connection-drop (the controller's RTDE and
  // primary servers vanish 0.5 s into the opening), frame-loss (the verification camera
  // delivers no frame).
  std::string fault = "none";
};

// One simulated trial after calibration: the cell, the demonstration, detection, planning and
// execution; the result as drawerctl demo's JSON, and a row in the workspace.
struct SimTrialConfig {
  sim::Scenario scenario;
  sim::DemoOptions demo;
  std::string fault = "none";
  double speedup = 5.0;
  bool step = false, quiet = false;
  std::string scenario_name;
  std::int64_t seed = 1;
  double calibration_s = 0.0;  // added to the trial's duration
};

nlohmann::json run_simulated_trial(const SimTrialConfig& c, calibration::CalibrationFile cal,
                                   double cal_et, double cal_er, const fs::path& folder,
                                   const std::string& folder_name, workflow::Workspace& ws) {
  const auto t0 = std::chrono::steady_clock::now();
  sim::Scenario scenario = c.scenario;
  if (c.demo.q)
    scenario.initial_q = c.demo.q;
  else if (scenario.recording_q)
    scenario.initial_q = scenario.recording_q;
  if (c.fault == "stuck") {
    for (auto& cab : scenario.cabinets) {
      for (auto& dr : cab.drawers) {
        if (c.demo.part.empty() || cab.name + "/" + dr.name == c.demo.part)
          dr.coulomb_friction_n = 400.0;
      }
      for (auto& door : cab.doors) {
        if (cab.name + "/" + door.name == c.demo.part) door.coulomb_friction_nm = 150.0;
      }
    }
  }
  cal.tcp_to_gripper =
      calibration::CalibrationFile::TcpToGripper{scenario.tool.gripper_mount, "measured"};
  calibration::write_calibration(cal, folder / "calibration.json");

  // 2. The cell, and the robot at its capture pose.
  SimCellServers cell(scenario, c.speedup, true);
  UrTrialRobot robot("127.0.0.1", cell.rtde->port(), cell.primary->primary_port());
  ModbusTrialGripper gripper("127.0.0.1", cell.gripper->port());
  SimTrialCamera camera(scenario, *cell.controller, static_cast<std::uint64_t>(c.seed) * 31 + 7,
                        c.fault == "frame-loss");
  workflow::TrialOptions to;
  to.folder = folder;
  to.step_through = c.step;
  if (c.step) {
    to.go = [](workflow::TrialStep s) {
      std::cerr << "next: " << workflow::to_string(s)
                << " - press Enter to go, q to abort: " << std::flush;
      std::string line;
      std::getline(std::cin, line);
      return line != "q";
    };
  }
  std::thread dropper;
  to.progress = [&c, &cell, &dropper](const std::string& s) {
    if (!c.quiet) std::cerr << "demo: " << s << "\n";
    if (c.fault == "connection-drop" && s == "open: started" && !dropper.joinable()) {
      dropper = std::thread([&cell] {
        std::this_thread::sleep_for(500ms);
        cell.rtde->stop();
        cell.primary->stop();
      });
    }
  };
  workflow::TrialRunner runner(robot, gripper, camera, scenario.robot, to);
  runner.log_event(
      "calibration", "done",
      "T_T_C error " + std::to_string(cal_et * 1000.0) + " mm, " + std::to_string(cal_er) + " deg");
  runner.log_event("capture pose", "done", "robot at the recording pose");

  // 3. The demonstration: a simulated person opens and closes the drawer in front of the camera.
  const sim::DemoOptions& d = c.demo;
  runner.log_event("record demonstration", "started", c.demo.part);
  const std::string truth_text = sim::write_demonstration(scenario, d, folder / "demo");
  runner.log_event("record demonstration", "done", std::to_string(d.frames) + " frames");

  // 4. Detect.
  const vision::DepthSequence seq = vision::load_depth_sequence(folder / "demo");
  vision::DetectorOptions dopt;
  const Eigen::Isometry3d capture =
      geometry::to_isometry(geometry::UrPose::from_array(seq.tcp_poses.front()));
  dopt.up_in_camera =
      (capture * cal.hand_eye->T_T_C).linear().transpose() * Eigen::Vector3d::UnitZ();
  vision::DetectionResult model = vision::detect(seq, dopt);
  if (c.fault == "grasp-miss" && model.handle_C) {
    // The detected handle 3 cm lower than it is (along the front's z_A, "up").
    *model.handle_C -= Eigen::Isometry3d(model.T_C_A).linear().col(2) * 0.03;
  }
  write_file_atomically(folder / "model.json", vision::model_to_json(model).dump(2) + "\n");
  const auto truth = nlohmann::json::parse(truth_text);
  Eigen::Matrix4d T_true = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 4; ++r) {
    for (int col = 0; col < 4; ++col) T_true(r, col) = truth["T_C_A"][r][col].get<double>();
  }
  const double centre_error = (model.T_C_A.block<3, 1>(0, 3) - T_true.block<3, 1>(0, 3)).norm();
  // Detection is right when the class is the true one and the front is where it is.
  const bool detection_ok = vision::to_string(model.cls) == truth["class"].get<std::string>() &&
                            model.confidence >= 0.5 && centre_error <= 0.01;
  runner.log_event("detect", detection_ok ? "done" : "failed",
                   vision::to_string(model.cls) + ", confidence " +
                       std::to_string(model.confidence) + ", front centre " +
                       std::to_string(centre_error * 1000.0) + " mm from the truth");

  // 5. Plan, then execute.
  workflow::TrialResult result;
  planning::TrialPlan plan;
  std::string plan_refusal;
  if (model.cls == vision::ArticulationClass::kDrawer ||
      model.cls == vision::ArticulationClass::kDoor) {
    workflow::TrialPlanRequest req;
    req.model = &model;
    req.calibration = &cal;
    req.capture_T_B_T = capture;
    req.q_now = cell.controller->state().actual_q;
    try {
      plan = workflow::plan_from_model(scenario.robot, req, (folder / "model.json").string(),
                                       (folder / "calibration.json").string());
    } catch (const InputError& e) {
      plan_refusal = e.problem();
    }
    if (!plan.feasible && plan_refusal.empty())
      plan_refusal = plan.failure + " at " + plan.failed_pose;
    runner.log_event("plan", plan.feasible ? "done" : "refused", plan_refusal);
    if (plan.feasible) result = runner.run(plan, model, cal.hand_eye->T_T_C, capture);
    if (result.protective_stop) {
      // What the simulated controller saw (a real controller says it on the pendant).
      runner.log_event("simulator", "note",
                       "protective stop: " + cell.controller->cell_state().last_protective_stop);
    }
  } else {
    plan_refusal = "no drawer or door to plan for: " + model.reason;
    runner.log_event("plan", "refused", plan_refusal);
  }
  if (dropper.joinable()) dropper.join();
  const bool protection_ok = plan.feasible && !result.protective_stop;
  const bool open_close_ok = result.completed && result.opened && result.closed;
  const bool success = detection_ok && protection_ok && open_close_ok;
  std::string comment = !plan.feasible ? "robot protection: " + plan_refusal : result.comment;
  if (!detection_ok)
    comment = "detection: " + runner_detection_note(model, centre_error) + "; " + comment;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() +
      c.calibration_s;

  workflow::Workspace::TrialRow row;
  row.created_utc = calibration::utc_now_iso8601();
  row.folder = folder_name;
  row.scenario = c.scenario_name;
  row.seed = c.seed;
  row.detection = detection_ok;
  row.robot_protection = protection_ok;
  row.open_close = open_close_ok;
  row.opening_m = result.opening_achieved_m;
  row.peak_lateral_n = result.peak_lateral_n;
  row.rms_lateral_n = result.rms_lateral_n;
  row.duration_s = seconds;
  row.comment = comment;
  ws.add_trial(row);

  const nlohmann::json j = {
      {"fault", c.fault},
      {"phases",
       {{"detection", detection_ok},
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
      {"calibration", {{"error_translation_m", cal_et}, {"error_rotation_deg", cal_er}}},
      {"detection",
       {{"class", vision::to_string(model.cls)},
        {"confidence", model.confidence},
        {"centre_error_m", centre_error}}},
      {"force_log", (folder / "force.csv").string()},
      {"events", (folder / "events.jsonl").string()},
      {"scripts", (folder / "script.urscript").string()},
      {"trial_folder", folder.string()},
      {"seconds", seconds}};
  return j;
}

int run_demo_main(const DemoOptions& o) {
  if (!(o.speedup >= 1.0 && o.speedup <= 20.0)) {
    throw InputError("--speedup", "", "value " + std::to_string(o.speedup), "use 1..20");
  }
  const std::vector<std::string> faults = {"none", "grasp-miss", "stuck", "connection-drop",
                                           "frame-loss"};
  if (std::find(faults.begin(), faults.end(), o.fault) == faults.end()) {
    throw InputError("--fault", "", "\"" + o.fault + "\"",
                     "use none, grasp-miss, stuck, connection-drop or frame-loss");
  }
  const auto seed = static_cast<std::uint64_t>(o.seed);
  const auto t0 = std::chrono::steady_clock::now();
  const auto say = [&o](const std::string& s) {
    if (!o.json) std::cerr << "demo: " << s << "\n";
  };
  workflow::Workspace ws(o.workspace);
  const std::string name = ws.new_entry("trials", "-seed" + std::to_string(o.seed));
  const fs::path folder = fs::path(o.workspace) / name;
  fs::create_directories(folder);

  // 1. Calibration (hand-eye in the same cell type, with a board; T_T_G as an operator would
  //    measure it, thesis 5.3.2).
  double cal_et = 0.0, cal_er = 0.0;
  say("calibrating the camera (automatic viewpoints around a board)");
  calibration::CalibrationFile cal =
      simulated_calibration(o.scenario, seed, 10.0, &cal_et, &cal_er);
  SimTrialConfig cfg;
  cfg.scenario = sim::builtin_scenario(o.scenario, seed);
  cfg.demo.part = o.part;
  cfg.demo.frames = 20;
  cfg.demo.close_again = true;
  cfg.demo.opening = 0.25;
  // A door: the person swings it open by about 69 degrees (the plan takes that minus 5, capped
  // at 60), over 40 frames so that it turns less than the detector's 9 degrees a frame.
  for (const auto& cab : cfg.scenario.cabinets) {
    for (const auto& door : cab.doors) {
      if (cab.name + "/" + door.name != o.part) continue;
      cfg.demo.opening = 1.2;
      cfg.demo.frames = 40;
    }
  }
  cfg.fault = o.fault;
  cfg.speedup = o.speedup;
  cfg.step = o.step;
  cfg.quiet = o.json;
  cfg.scenario_name = o.scenario;
  cfg.seed = o.seed;
  cfg.calibration_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json j = run_simulated_trial(cfg, cal, cal_et, cal_er, folder, name, ws);
  const bool success = j["success"].get<bool>();
  const auto opened_text = [&j] {
    std::ostringstream s;
    s << std::fixed;
    if (j["door"].get<bool>()) {
      s << std::setprecision(1) << j["opening_achieved_rad"].get<double>() * 180.0 / M_PI
        << " deg of " << j["opening_planned_rad"].get<double>() * 180.0 / M_PI << " deg";
    } else {
      s << std::setprecision(3) << j["opening_achieved_m"].get<double>() << " m of "
        << j["opening_planned_m"].get<double>() << " m";
    }
    return s.str();
  };

  if (o.json) {
    print_json(j);
  } else {
    std::cout << "DrawerBench demo (scenario " << o.scenario << ", seed " << o.seed << ", "
              << o.part << ")\n"
              << std::fixed
              << "  detection:        " << (j["phases"]["detection"].get<bool>() ? "yes" : "no")
              << "  (" << j["detection"]["class"].get<std::string>() << ", confidence "
              << std::setprecision(2) << j["detection"]["confidence"].get<double>() << ", centre "
              << std::setprecision(1) << j["detection"]["centre_error_m"].get<double>() * 1000.0
              << " mm off)\n"
              << "  robot protection: "
              << (j["phases"]["robot_protection"].get<bool>() ? "yes" : "no") << "\n"
              << "  opening/closing:  " << (j["phases"]["open_close"].get<bool>() ? "yes" : "no")
              << "  (opened " << opened_text() << ")\n"
              << "  result:           " << (success ? "SUCCESS" : "FAILED") << " - "
              << j["comment"].get<std::string>() << "\n"
              << "  lateral force:    peak " << std::setprecision(1)
              << j["peak_lateral_n"].get<double>() << " N, RMS " << j["rms_lateral_n"].get<double>()
              << " N\n"
              << "  logs:             " << folder.string()
              << "/{force.csv, events.jsonl, script.urscript}\n";
  }
  return success ? 0 : 3;
}

}  // namespace

// ---------------------------------------------------------------- run (a real robot)

// No camera source for a real robot yet (camera sources come with core/camera): verification
// falls back on the robot's own travel along the axis, and the events say so.
class NoTrialCamera : public workflow::TrialCamera {
 public:
  std::optional<vision::DepthSequence> frame() override { return std::nullopt; }
};

struct RunOptions {
  std::string host;
  std::uint16_t rtde_port = 30004, primary_port = 30001, gripper_port = 502;
  std::string gripper_host;  // default: the robot's host
  std::string model, calibration, demo;
  bool step = false;
  std::string workspace = "drawerbench-runs";
  bool json = false;
};

int run_on_robot(const RunOptions& o) {
  const vision::DetectionResult model = vision::read_model(o.model);
  const calibration::CalibrationFile cal = calibration::read_calibration(o.calibration);
  const auto meta = recording::read_demonstration_meta(o.demo);
  const Eigen::Isometry3d capture =
      geometry::to_isometry(geometry::UrPose::from_array(meta.frames.front().tcp_pose));
  workflow::Workspace ws(o.workspace);
  const std::string name = ws.new_entry("trials", "-" + o.host);
  const fs::path folder = fs::path(o.workspace) / name;
  fs::create_directories(folder);
  UrTrialRobot robot(o.host, o.rtde_port, o.primary_port);
  ModbusTrialGripper gripper(o.gripper_host.empty() ? o.host : o.gripper_host, o.gripper_port);
  NoTrialCamera camera;
  // Where the robot is now: the first RTDE sample.
  std::optional<workflow::RobotSample> now;
  for (int i = 0; i < 200 && !now; ++i) {
    const auto samples = robot.take_samples();
    if (!samples.empty()) now = samples.back();
    std::this_thread::sleep_for(10ms);
  }
  if (!now) throw std::runtime_error("no RTDE data from " + o.host + " within 2 s");
  workflow::TrialPlanRequest req;
  req.model = &model;
  req.calibration = &cal;
  req.capture_T_B_T = capture;
  req.q_now = now->q;
  const kinematics::RobotModel& robot_model = kinematics::builtin_robot_model("ur5");
  const planning::TrialPlan plan =
      workflow::plan_from_model(robot_model, req, o.model, o.calibration);
  workflow::TrialOptions to;
  to.folder = folder;
  to.step_through = o.step;
  to.go = [](workflow::TrialStep st) {
    std::cerr << "next: " << workflow::to_string(st)
              << " - press Enter to go, q to abort: " << std::flush;
    std::string line;
    std::getline(std::cin, line);
    return line != "q";
  };
  if (!o.json) to.progress = [](const std::string& st) { std::cerr << "run: " << st << "\n"; };
  workflow::TrialRunner runner(robot, gripper, camera, robot_model, to);
  runner.log_event("plan", plan.feasible ? "done" : "refused", plan.failure);
  const workflow::TrialResult r = runner.run(plan, model, cal.hand_eye->T_T_C, capture);
  workflow::Workspace::TrialRow row;
  row.created_utc = calibration::utc_now_iso8601();
  row.folder = name;
  row.detection = model.cls == vision::ArticulationClass::kDrawer;
  row.robot_protection = plan.feasible && !r.protective_stop;
  row.open_close = r.completed;
  row.opening_m = r.opening_achieved_m;
  row.peak_lateral_n = r.peak_lateral_n;
  row.rms_lateral_n = r.rms_lateral_n;
  row.comment = r.comment;
  ws.add_trial(row);
  const nlohmann::json j = {{"feasible", plan.feasible},
                            {"completed", r.completed},
                            {"failed_step", r.failed_step},
                            {"comment", r.comment},
                            {"opening_achieved_m", r.opening_achieved_m},
                            {"peak_lateral_n", r.peak_lateral_n},
                            {"rms_lateral_n", r.rms_lateral_n},
                            {"force_log", (folder / "force.csv").string()},
                            {"events", (folder / "events.jsonl").string()}};
  if (o.json) {
    print_json(j);
  } else {
    std::cout << (r.completed ? "done: " : "ended: ") << r.comment << "\nlogs: " << folder.string()
              << "\n";
  }
  return r.completed ? 0 : 3;
}

// ---------------------------------------------------------------- campaign

struct CampaignOptions {
  int trials = 20;
  std::int64_t seed = 1;
  std::string preset = "mixed";
  double speedup = 10.0;
  std::string workspace = "drawerbench-campaign";
  bool json = false;
  int first_sample = 0;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

// A campaign's cell is set up as a lab sets one up: the robot reaches the part. The sample's
// true model (its ground truth, from a two-frame recording) goes to the planner with the
// campaign's calibration; when the planner refuses it (out of reach, a collision, a wrist
// singularity), no detector could make the trial work, and the sample is drawn again. Returns
// the planner's refusal, or "" when the true model can be planned (or the planner does not take
// that kind of part: then the trial itself reports it).
std::string true_model_refusal(const sim::DatasetSample& sample, calibration::CalibrationFile cal,
                               const fs::path& scratch) {
  // First the cheap test: the part's centre beyond the arm's reach (0.85 m from the shoulder
  // to the flange, plus the gripper and a margin) needs no recording to be refused.
  for (const auto& cab : sample.scenario.cabinets) {
    const auto far = [&](const std::string& part, const Eigen::Vector2d& centre_K) {
      if (cab.name + "/" + part != sample.demo.part) return false;
      const Eigen::Vector3d c_B = sample.scenario.base_pose.inverse() * cab.pose *
                                  Eigen::Vector3d(0.0, centre_K.x(), centre_K.y());
      return (c_B - Eigen::Vector3d(0.0, 0.0, 0.089)).norm() > 1.3;
    };
    for (const auto& d : cab.drawers) {
      if (far(d.name, d.center_m)) return "out of the robot's reach at the front";
    }
    for (const auto& d : cab.doors) {
      if (far(d.name, d.center_m)) return "out of the robot's reach at the front";
    }
  }
  sim::DemoOptions d = sample.demo;
  d.frames = 2;
  d.write_labels = false;
  d.distractor.reset();
  const auto truth = nlohmann::json::parse(sim::write_demonstration(sample.scenario, d, scratch));
  fs::remove_all(scratch);
  vision::DetectionResult m;
  const bool door = truth["class"].get<std::string>() == "door";
  m.cls = door ? vision::ArticulationClass::kDoor : vision::ArticulationClass::kDrawer;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m.T_C_A(r, c) = truth["T_C_A"][r][c].get<double>();
  }
  m.width_m = truth["width_m"].get<double>();
  m.height_m = truth["height_m"].get<double>();
  const auto vec = [&](const char* key) {
    return Eigen::Vector3d(truth[key][0].get<double>(), truth[key][1].get<double>(),
                           truth[key][2].get<double>());
  };
  m.handle_C = vec("handle_C");
  m.opening_direction_C = -m.T_C_A.block<3, 1>(0, 0);
  m.confidence = 1.0;
  if (door) {
    m.hinge_point_C = vec("hinge_point_C");
    m.hinge_axis_C = vec("hinge_axis_C");
    m.states_rad = {0.0, sample.demo.opening};
  } else {
    m.states_m = {0.0, sample.demo.opening};
  }
  cal.tcp_to_gripper =
      calibration::CalibrationFile::TcpToGripper{sample.scenario.tool.gripper_mount, "measured"};
  workflow::TrialPlanRequest req;
  req.model = &m;
  req.calibration = &cal;
  req.capture_T_B_T = kinematics::forward_kinematics(sample.scenario.robot, *sample.demo.q);
  req.q_now = sample.demo.q;
  try {
    const planning::TrialPlan plan =
        workflow::plan_from_model(sample.scenario.robot, req, "true model", "campaign calibration");
    return plan.feasible ? "" : plan.failure + " at " + plan.failed_pose;
  } catch (const InputError&) {
    return "";
  }
}

int run_campaign(const CampaignOptions& o) {
  if (o.trials < 1 || o.trials > 10000) {
    throw InputError("--trials", "", "value " + std::to_string(o.trials), "use 1..10000 trials");
  }
  if (o.first_sample < 0) {
    throw InputError("--first-sample", "", "value " + std::to_string(o.first_sample),
                     "use a sample number of 0 or more");
  }
  if (!(o.speedup >= 1.0 && o.speedup <= 20.0)) {
    throw InputError("--speedup", "", "value " + std::to_string(o.speedup), "use 1..20");
  }
  bool known = false;
  for (const auto& p : sim::dataset_presets()) known = known || p.name == o.preset;
  if (!known) {
    std::string names;
    for (const auto& p : sim::dataset_presets()) names += (names.empty() ? "" : ", ") + p.name;
    throw InputError("--preset", "", "unknown preset \"" + o.preset + "\"", "use one of " + names);
  }
  const auto t0 = std::chrono::steady_clock::now();
  workflow::Workspace ws(o.workspace);
  const std::string base = ws.new_entry("campaigns", "-seed" + std::to_string(o.seed));
  // One calibration for the campaign, as in a lab: the tool does not change between trials.
  double cal_et = 0.0, cal_er = 0.0;
  const calibration::CalibrationFile cal = simulated_calibration(
      "thesis_two_drawers", static_cast<std::uint64_t>(o.seed), 10.0, &cal_et, &cal_er);
  nlohmann::json trials = nlohmann::json::array();
  int det = 0, prot = 0, oc = 0, full = 0;
  std::vector<double> peaks;
  int next_sample = o.first_sample, redrawn = 0;
  std::map<std::string, int> redraw_reasons;
  for (int i = 0; i < o.trials; ++i) {
    const std::string name = base + "/trial-" + std::to_string(i);
    const fs::path folder = fs::path(o.workspace) / name;
    fs::create_directories(folder);
    nlohmann::json t = {{"trial", i + 1}};
    try {
      sim::DatasetSample sample;
      for (int tries = 0;; ++tries) {
        sample = sim::generate_sample(o.preset, static_cast<std::uint64_t>(o.seed), next_sample++);
        const std::string refusal = true_model_refusal(sample, cal, folder / "reach-check");
        if (refusal.empty()) break;
        ++redrawn;
        // The reason without the numbers, so that the summary groups them.
        std::string kind = refusal.substr(0, refusal.find_first_of("0123456789(:"));
        while (!kind.empty() && kind.back() == ' ') kind.pop_back();
        ++redraw_reasons[kind];
        if (tries >= 50) {
          throw std::runtime_error("50 cells in a row the robot cannot work in; last: " + refusal);
        }
      }
      t["sample"] = next_sample - 1;
      SimTrialConfig cfg;
      cfg.scenario = sample.scenario;
      cfg.demo = sample.demo;
      cfg.demo.close_again = true;
      cfg.speedup = o.speedup;
      cfg.quiet = true;
      cfg.scenario_name = o.preset + " #" + std::to_string(i);
      cfg.seed = o.seed;
      const nlohmann::json j = run_simulated_trial(cfg, cal, cal_et, cal_er, folder, name, ws);
      t["view"] = sample.view;
      t["part"] = sample.door ? "door" : "drawer";
      t["distance_m"] = sample.distance_m;
      t["detection"] = j["phases"]["detection"];
      t["robot_protection"] = j["phases"]["robot_protection"];
      t["open_close"] = j["phases"]["open_close"];
      t["success"] = j["success"];
      t["comment"] = j["comment"];
      t["peak_lateral_n"] = j["peak_lateral_n"];
      t["rms_lateral_n"] = j["rms_lateral_n"];
      t["trial_folder"] = j["trial_folder"];
      if (j["opening_achieved_m"].get<double>() > 0.0)
        peaks.push_back(j["peak_lateral_n"].get<double>());
    } catch (const std::exception& e) {
      // A trial that cannot even start is a recorded failure, never the end of the campaign.
      t["detection"] = false;
      t["robot_protection"] = false;
      t["open_close"] = false;
      t["success"] = false;
      t["comment"] = std::string("could not run: ") + e.what();
      t["peak_lateral_n"] = 0.0;
    }
    det += t["detection"].get<bool>() ? 1 : 0;
    prot += t["robot_protection"].get<bool>() ? 1 : 0;
    oc += t["open_close"].get<bool>() ? 1 : 0;
    full += t["success"].get<bool>() ? 1 : 0;
    if (!o.json) {
      std::cerr << "campaign: trial " << i + 1 << "/" << o.trials << ": "
                << (t["success"].get<bool>() ? "success"
                                             : "failed - " + t["comment"].get<std::string>())
                << "\n";
    }
    trials.push_back(t);
  }
  const double n = o.trials;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json totals = {{"count", o.trials},
                                 {"full_success_rate", full / n},
                                 {"detection_rate", det / n},
                                 {"protection_rate", prot / n},
                                 {"open_close_rate", oc / n},
                                 {"median_peak_lateral_n", percentile(peaks, 0.5)},
                                 {"p95_peak_lateral_n", percentile(peaks, 0.95)},
                                 {"seconds", seconds},
                                 {"samples_redrawn", redrawn},
                                 {"redraw_reasons", redraw_reasons}};
  if (o.json) {
    print_json(
        {{"preset", o.preset},
         {"seed", o.seed},
         {"trials", trials},
         {"totals", totals},
         {"calibration", {{"error_translation_m", cal_et}, {"error_rotation_deg", cal_er}}}});
    return 0;
  }
  // The thesis's table 6.1 (per trial) and 6.2 (totals).
  std::cout << "Table 6.1: trials (" << o.preset << ", seed " << o.seed << ")\n"
            << " trial  view    part    detection  protection  open/close  comment\n";
  const auto yn = [](const nlohmann::json& v) { return v.get<bool>() ? "yes" : "no "; };
  for (const auto& t : trials) {
    std::cout << std::setw(6) << t["trial"].get<int>() << "  " << std::setw(6) << std::left
              << t.value("view", std::string("-")) << "  " << std::setw(6)
              << t.value("part", std::string("-")) << std::right << "  " << yn(t["detection"])
              << "        " << yn(t["robot_protection"]) << "         " << yn(t["open_close"])
              << "         " << t["comment"].get<std::string>() << "\n";
  }
  const auto pct = [n](int k) {
    std::ostringstream s;
    s << k << " (" << std::fixed << std::setprecision(1) << 100.0 * k / n << " %)";
    return s.str();
  };
  std::cout << "\nTable 6.2: totals over " << o.trials << " trials\n"
            << "  detection        " << pct(det) << "\n"
            << "  robot protection " << pct(prot) << "\n"
            << "  opening/closing  " << pct(oc) << "\n"
            << "  full success     " << pct(full) << "   (thesis: 15 of 24, 62.5 %)\n"
            << std::fixed << std::setprecision(2)
            << "lateral force while opening and closing: median of per-trial peaks "
            << percentile(peaks, 0.5) << " N, p95 " << percentile(peaks, 0.95) << " N\n"
            << std::setprecision(1) << seconds << " s in all\n";
  if (redrawn > 0) {
    std::cout << redrawn << " drawn cells were set up again because the robot could not work "
              << "in them (the planner refused their true model):";
    for (const auto& [why, count] : redraw_reasons) std::cout << " " << why << " (" << count << ")";
    std::cout << "\n";
  }
  return 0;
}

void add_demo_commands(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<DemoOptions>();
  auto* d = app.add_subcommand("demo",
                               "the main job on the built-in simulated cell: calibrate, record, "
                               "detect, plan, open and close, verify");
  d->add_option("--seed", o->seed, "scenario and noise seed")->capture_default_str();
  d->add_option("--scenario", o->scenario, "built-in scenario")->capture_default_str();
  d->add_option("--part", o->part, "the drawer (cabinet/drawer)")->capture_default_str();
  d->add_option("--speedup", o->speedup, "simulated clock speed-up")->capture_default_str();
  d->add_option("--workspace", o->workspace, "workspace folder for the logs")
      ->capture_default_str();
  d->add_flag("--step", o->step, "wait for Enter before each motion");
  d->add_option("--fault", o->fault,
                "inject a fault: none, grasp-miss, stuck, connection-drop, frame-loss")
      ->capture_default_str();
  d->add_flag("--json", o->json, "print JSON");
  d->callback([o, &exit_code] { exit_code = run_demo_main(*o); });

  auto ro = std::make_shared<RunOptions>();
  auto* rn = app.add_subcommand(
      "run", "execute a planned trial on a robot (RTDE, primary, the gripper's Modbus)");
  rn->add_option("--host", ro->host, "the robot's address")->required();
  rn->add_option("--rtde-port", ro->rtde_port, "RTDE port")->capture_default_str();
  rn->add_option("--primary-port", ro->primary_port, "primary interface port")
      ->capture_default_str();
  rn->add_option("--gripper-host", ro->gripper_host,
                 "the gripper's Modbus TCP address (default: --host)");
  rn->add_option("--gripper-port", ro->gripper_port, "the gripper's Modbus TCP port")
      ->capture_default_str();
  rn->add_option("--model", ro->model, "detected model")->required();
  rn->add_option("--calibration", ro->calibration, "calibration file")->required();
  rn->add_option("--demo", ro->demo, "the demonstration (capture pose)")->required();
  rn->add_flag("--step", ro->step, "wait for Enter before each motion");
  rn->add_option("--workspace", ro->workspace, "workspace folder for the logs")
      ->capture_default_str();
  rn->add_flag("--json", ro->json, "print JSON");
  rn->callback([ro, &exit_code] { exit_code = run_on_robot(*ro); });

  auto c = std::make_shared<CampaignOptions>();
  auto* cp = app.add_subcommand("campaign",
                                "randomised simulated trials on the fast clock, with the "
                                "thesis's tables 6.1 and 6.2");
  cp->add_option("--trials", c->trials, "number of trials")->capture_default_str();
  cp->add_option("--seed", c->seed, "campaign seed")->capture_default_str();
  cp->add_option("--first-sample", c->first_sample,
                 "draw cells from this sample of the preset on (to run one trial again: the "
                 "sample a trial's JSON names)")
      ->capture_default_str();
  cp->add_option("--preset", c->preset, "conditions (sim dataset presets: mixed, thesis, hard)")
      ->capture_default_str();
  cp->add_option("--speedup", c->speedup, "simulated clock speed-up")->capture_default_str();
  cp->add_option("--workspace", c->workspace, "workspace folder for the logs")
      ->capture_default_str();
  cp->add_flag("--json", c->json, "print JSON");
  cp->callback([c, &exit_code] { exit_code = run_campaign(*c); });
}

}  // namespace drawerbench::cli
