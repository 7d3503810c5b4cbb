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
#include "core/robot/primary_client.hpp"
#include "core/robot/robotiq_gripper_client.hpp"
#include "core/robot/rtde_client.hpp"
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
  std::string stamp = calibration::utc_now_iso8601();
  std::replace(stamp.begin(), stamp.end(), ':', '-');
  std::string name = "trials/" + stamp + "-seed" + std::to_string(o.seed);
  for (int i = 2; fs::exists(fs::path(o.workspace) / name); ++i) name += "-" + std::to_string(i);
  const fs::path folder = fs::path(o.workspace) / name;
  fs::create_directories(folder);

  // 1. Calibration (hand-eye in the same cell type, with a board; T_T_G as an operator would
  //    measure it, thesis 5.3.2).
  double cal_et = 0.0, cal_er = 0.0;
  say("calibrating the camera (automatic viewpoints around a board)");
  calibration::CalibrationFile cal =
      simulated_calibration(o.scenario, seed, 10.0, &cal_et, &cal_er);
  sim::Scenario scenario = sim::builtin_scenario(o.scenario, seed);
  if (scenario.recording_q) scenario.initial_q = scenario.recording_q;
  if (o.fault == "stuck") {
    for (auto& cab : scenario.cabinets) {
      for (auto& dr : cab.drawers) {
        if (cab.name + "/" + dr.name == o.part) dr.coulomb_friction_n = 400.0;
      }
    }
  }
  cal.tcp_to_gripper =
      calibration::CalibrationFile::TcpToGripper{scenario.tool.gripper_mount, "measured"};
  calibration::write_calibration(cal, folder / "calibration.json");

  // 2. The cell, and the robot at its capture pose.
  SimCellServers cell(scenario, o.speedup, true);
  UrTrialRobot robot("127.0.0.1", cell.rtde->port(), cell.primary->primary_port());
  ModbusTrialGripper gripper("127.0.0.1", cell.gripper->port());
  SimTrialCamera camera(scenario, *cell.controller, seed * 31 + 7, o.fault == "frame-loss");
  workflow::TrialOptions to;
  to.folder = folder;
  to.step_through = o.step;
  if (o.step) {
    to.go = [](workflow::TrialStep s) {
      std::cerr << "next: " << workflow::to_string(s)
                << " - press Enter to go, q to abort: " << std::flush;
      std::string line;
      std::getline(std::cin, line);
      return line != "q";
    };
  }
  std::thread dropper;
  to.progress = [&o, &cell, &dropper](const std::string& s) {
    if (!o.json) std::cerr << "demo: " << s << "\n";
    if (o.fault == "connection-drop" && s == "open: started" && !dropper.joinable()) {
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
  runner.log_event("capture pose", "done", "robot at the scenario's recording pose");

  // 3. The demonstration: a simulated person opens and closes the drawer in front of the camera.
  sim::DemoOptions d;
  d.part = o.part;
  d.frames = 20;
  d.close_again = true;
  d.opening = 0.25;
  runner.log_event("record demonstration", "started", o.part);
  const std::string truth_text = sim::write_demonstration(scenario, d, folder / "demo");
  runner.log_event("record demonstration", "done", "20 frames");

  // 4. Detect.
  const vision::DepthSequence seq = vision::load_depth_sequence(folder / "demo");
  vision::DetectorOptions dopt;
  const Eigen::Isometry3d capture =
      geometry::to_isometry(geometry::UrPose::from_array(seq.tcp_poses.front()));
  dopt.up_in_camera =
      (capture * cal.hand_eye->T_T_C).linear().transpose() * Eigen::Vector3d::UnitZ();
  vision::DetectionResult model = vision::detect(seq, dopt);
  if (o.fault == "grasp-miss" && model.handle_C) {
    // The detected handle 3 cm lower than it is (along the front's z_A, "up").
    *model.handle_C -= Eigen::Isometry3d(model.T_C_A).linear().col(2) * 0.03;
  }
  write_file_atomically(folder / "model.json", vision::model_to_json(model).dump(2) + "\n");
  const auto truth = nlohmann::json::parse(truth_text);
  Eigen::Matrix4d T_true = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T_true(r, c) = truth["T_C_A"][r][c].get<double>();
  }
  const double centre_error = (model.T_C_A.block<3, 1>(0, 3) - T_true.block<3, 1>(0, 3)).norm();
  const bool detection_ok = model.cls == vision::ArticulationClass::kDrawer &&
                            model.confidence >= 0.5 && centre_error <= 0.01;
  runner.log_event("detect", detection_ok ? "done" : "failed",
                   vision::to_string(model.cls) + ", confidence " +
                       std::to_string(model.confidence) + ", front centre " +
                       std::to_string(centre_error * 1000.0) + " mm from the truth");

  // 5. Plan, then execute.
  workflow::TrialResult result;
  planning::TrialPlan plan;
  std::string plan_refusal;
  if (model.cls == vision::ArticulationClass::kDrawer) {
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
  } else {
    plan_refusal = "no drawer to plan for: " + model.reason;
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
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  workflow::Workspace::TrialRow row;
  row.created_utc = calibration::utc_now_iso8601();
  row.folder = name;
  row.scenario = o.scenario;
  row.seed = o.seed;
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
      {"fault", o.fault},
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
  if (o.json) {
    print_json(j);
  } else {
    std::cout << "DrawerBench demo (scenario " << o.scenario << ", seed " << o.seed << ", "
              << o.part << ")\n"
              << "  detection:        " << (detection_ok ? "yes" : "no") << "  ("
              << vision::to_string(model.cls) << ", confidence " << std::fixed
              << std::setprecision(2) << model.confidence << ", centre " << std::setprecision(1)
              << centre_error * 1000.0 << " mm off)\n"
              << "  robot protection: " << (protection_ok ? "yes" : "no") << "\n"
              << "  opening/closing:  " << (open_close_ok ? "yes" : "no") << "  (opened "
              << std::setprecision(3) << result.opening_achieved_m << " m of " << plan.opening_m
              << " m)\n"
              << "  result:           " << (success ? "SUCCESS" : "FAILED") << " - " << comment
              << "\n"
              << "  lateral force:    peak " << std::setprecision(1) << result.peak_lateral_n
              << " N, RMS " << result.rms_lateral_n << " N\n"
              << "  logs:             " << folder.string()
              << "/{force.csv, events.jsonl, script.urscript}\n";
  }
  return success ? 0 : 3;
}

}  // namespace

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
}

}  // namespace drawerbench::cli
