// drawerctl demo: the main job on the embedded simulator. The cell is started in-process and
// driven through the same clients a real UR uses (RTDE, primary interface, the gripper's Modbus
// TCP): calibrate, record a simulated human demonstration through the robot's camera, detect,
// plan, execute with force control, verify, and report the thesis's three phases.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include "app/drawerctl/cli_args.hpp"
#include "app/drawerctl/commands.hpp"
#include "app/session/robot_trial.hpp"
#include "app/session/sim_cell.hpp"
#include "app/session/simulated_trial.hpp"
#include "app/session/ur_ports.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/common/file_io.hpp"
#include "core/common/input_error.hpp"
#include "core/common/statistics.hpp"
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

// ---------------------------------------------------------------- the demo

// --max-looks, for demo and campaign: the looks after the first, at most (SimulatedTrialConfig).
void check_max_looks(int max_looks) {
  if (max_looks < 0 || max_looks > 2) {
    throw InputError("--max-looks", "", "value " + std::to_string(max_looks),
                     "use 0..2 looks after the first");
  }
}

struct DemoOptions {
  std::int64_t seed = 1;
  std::string scenario = "thesis_two_drawers";
  std::string part = "cabinet/lower";
  double speedup = 5.0;
  std::string workspace = "drawerbench-demo";
  bool step = false;
  bool json = false;
  bool no_second_look = false;
  int max_looks = 2;  // looks after the first, at most
  // Injected faults (safety tests and training): none, grasp-miss (the detected handle 3 cm too
  // low), stuck (the drawer's friction 400 N), connection-drop (the controller's RTDE and
  // primary servers vanish 0.5 s into the opening), frame-loss (the verification camera
  // delivers no frame), gripper-fault (the gripper reports an activation fault, never moves).
  std::string fault = "none";
};

// One simulated trial after calibration, in one go: the cell, the demonstration, detection,
// planning and execution; the result as drawerctl demo's JSON, and a row in the workspace.
struct SimTrialConfig : session::SimulatedTrialConfig {
  bool step = false, quiet = false;
};

nlohmann::json run_simulated_trial(const SimTrialConfig& c, calibration::CalibrationFile cal,
                                   double cal_et, double cal_er, const fs::path& folder,
                                   const std::string& folder_name, workflow::Workspace& ws,
                                   std::mutex* ws_mutex = nullptr) {
  session::TrialHooks hooks;
  hooks.step_through = c.step;
  if (c.step) {
    hooks.go = [](workflow::TrialStep s) {
      std::cerr << "next: " << workflow::to_string(s)
                << " - press Enter to go, q to abort: " << std::flush;
      std::string line;
      std::getline(std::cin, line);
      return line != "q";
    };
  }
  if (!c.quiet) hooks.progress = [](const std::string& s) { std::cerr << "demo: " << s << "\n"; };
  session::SimulatedTrial trial(c, std::move(cal), cal_et, cal_er, folder, folder_name, hooks);
  trial.start_cell();
  trial.record();
  trial.detect();
  trial.look_again();
  trial.plan();
  trial.execute();
  if (ws_mutex == nullptr) return trial.finish(ws);
  std::lock_guard lock(*ws_mutex);
  return trial.finish(ws);
}

int run_demo_main(const DemoOptions& o) {
  if (!(o.speedup >= 1.0 && o.speedup <= 20.0)) {
    throw InputError("--speedup", "", "value " + std::to_string(o.speedup), "use 1..20");
  }
  session::check_simulated_fault(o.fault, "--fault");
  check_max_looks(o.max_looks);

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
      session::simulated_calibration(o.scenario, seed, 10.0, &cal_et, &cal_er);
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
  cfg.second_look = !o.no_second_look;
  cfg.max_looks = o.max_looks;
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
              << (j["second_look"]["looked"].get<bool>() ||
                          !j["second_look"]["reason"].get<std::string>().empty()
                      ? "  second look:      " + j["second_look"]["reason"].get<std::string>() +
                            "; " + j["second_look"]["outcome"].get<std::string>() + "\n"
                      : std::string())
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

struct RunOptions {
  std::string host;
  std::uint16_t rtde_port = 30004, primary_port = 30001, gripper_port = 502;
  std::string gripper_host;  // default: the robot's host
  std::string model, calibration, demo;
  std::string robot = "ur5";  // built-in model: ur5 (CB3) or ur5e (e-Series)
  bool step = false;
  std::string workspace = "drawerbench-runs";
  bool json = false;
};

int run_on_robot(const RunOptions& o) {
  session::RobotTrialConfig c;
  c.host = o.host;
  c.rtde_port = o.rtde_port;
  c.primary_port = o.primary_port;
  c.gripper_port = o.gripper_port;
  c.gripper_host = o.gripper_host;
  c.robot = o.robot;
  c.model = vision::read_model(o.model);
  c.model_source = o.model;
  c.calibration = calibration::read_calibration(o.calibration);
  c.calibration_source = o.calibration;
  c.demo_dir = o.demo;
  workflow::Workspace ws(o.workspace);
  const std::string name = ws.new_entry("trials", "-" + o.host);
  session::TrialHooks hooks;
  hooks.step_through = o.step;
  hooks.go = [](workflow::TrialStep st) {
    std::cerr << "next: " << workflow::to_string(st)
              << " - press Enter to go, q to abort: " << std::flush;
    std::string line;
    std::getline(std::cin, line);
    return line != "q";
  };
  if (!o.json) hooks.progress = [](const std::string& st) { std::cerr << "run: " << st << "\n"; };
  session::RobotTrial trial(c, fs::path(o.workspace) / name, name, hooks);
  trial.connect();
  trial.plan();
  trial.execute();
  const nlohmann::json j = trial.finish(ws);
  const bool completed = j["completed"].get<bool>();
  if (o.json) {
    print_json(j);
  } else {
    std::cout << (completed ? "done: " : "ended: ") << j["comment"].get<std::string>()
              << "\nlogs: " << j["trial_folder"].get<std::string>() << "\n";
  }
  return completed ? 0 : 3;
}

// ---------------------------------------------------------------- campaign

struct CampaignOptions {
  int trials = 20;
  std::int64_t seed = 1;
  std::string preset = "mixed";
  // The fastest clock the campaign allows: 40 trials (seed 2026) ended in the same phases at
  // 10x and 20x, with the same lateral forces within 0.1 N (docs/benchmarks.md).
  double speedup = 20.0;
  std::string workspace = "drawerbench-campaign";
  bool json = false;
  int first_sample = 0;
  int frames = 20;  // per demonstration, as in the detection benchmark's dataset
  bool no_second_look = false;
  int max_looks = 2;  // looks after the first, at most
  int jobs = 0;       // trials at a time; 0: one per core, at most 4
};

// A campaign's cell is set up as a lab sets one up: the robot reaches the part. The sample's
// true model (its ground truth, from a two-frame recording) goes to the planner with the
// campaign's calibration; when the planner refuses it (out of reach, a collision, a wrist
// singularity), no detector could make the trial work, and the sample is drawn again. Returns
// the planner's refusal, or "" when the true model can be planned (or the planner does not take
// that kind of part: then the trial itself reports it).
std::string true_model_refusal(const sim::DatasetSample& sample, calibration::CalibrationFile cal) {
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
  const auto truth = nlohmann::json::parse(sim::demonstration_truth(sample.scenario, d));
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
  // Room for the detector's error: a cell is one the robot can work in when the true model
  // stays in reach by the largest compliance margin (1.5 cm for drawers, 3 cm for doors) at
  // every waypoint, the closed part's included, where the trial's own plan needs less there (a
  // cell at the very edge of the reach would fail on a few millimetres of detection error).
  req.options.closed_compliance_margin_m =
      door ? req.options.door_compliance_margin_m : req.options.compliance_margin_m;
  req.options.compliance_margin_per_m = 0.0;
  req.options.door_compliance_margin_per_rad = 0.0;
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
  check_max_looks(o.max_looks);
  if (o.jobs < 0 || o.jobs > 16) {
    throw InputError("--jobs", "", "value " + std::to_string(o.jobs),
                     "use 0 (one trial per core) .. 16 trials at a time");
  }
  if (o.first_sample < 0) {
    throw InputError("--first-sample", "", "value " + std::to_string(o.first_sample),
                     "use a sample number of 0 or more");
  }
  if (!(o.speedup >= 1.0 && o.speedup <= 20.0)) {
    throw InputError("--speedup", "", "value " + std::to_string(o.speedup), "use 1..20");
  }
  if (o.frames < 5 || o.frames > 300) {
    throw InputError("--frames", "", "value " + std::to_string(o.frames),
                     "use 5..300 frames per demonstration (the detector needs at least 5)");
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
  const calibration::CalibrationFile cal = session::simulated_calibration(
      "thesis_two_drawers", static_cast<std::uint64_t>(o.seed), 10.0, &cal_et, &cal_er);
  int det = 0, prot = 0, oc = 0, full = 0;
  std::vector<double> peaks;
  int next_sample = o.first_sample, redrawn = 0, looked = 0, third = 0;
  std::map<std::string, int> redraw_reasons;
  // The campaign's demonstrations are a detection dataset too (its conditions, with every part
  // closed again and in the robot's reach): `drawerctl eval detect --dataset <campaign folder>`.
  nlohmann::json index = {{"format", "drawerbench-dataset"},
                          {"version", 1},
                          {"preset", o.preset},
                          {"seed", o.seed},
                          {"samples", nlohmann::json::array()}};
  // Trials run on `jobs` threads, each with its own simulated cell (its servers on ports of
  // their own on 127.0.0.1) and clock. Trial i always gets the same cell: the cells are drawn
  // in trial order under the lock, as one thread would draw them. The tables, the totals and
  // the index list the trials in their order; the workspace database in the order they ended.
  const int jobs = std::min(
      o.jobs > 0 ? o.jobs
                 : static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1U, 4U)),
      o.trials);
  std::mutex mutex;
  int next_trial = 0, done = 0;
  std::vector<nlohmann::json> results(static_cast<std::size_t>(o.trials));
  std::map<int, nlohmann::json> index_entries;  // by trial
  const auto worker = [&] {
    for (;;) {
      sim::DatasetSample sample;
      int i = 0;
      nlohmann::json t;
      std::string draw_error;
      {
        std::lock_guard lock(mutex);
        if (next_trial >= o.trials) return;
        i = next_trial++;
        t = {{"trial", i + 1}};
        try {
          for (int tries = 0;; ++tries) {
            sample =
                sim::generate_sample(o.preset, static_cast<std::uint64_t>(o.seed), next_sample++);
            const std::string refusal = true_model_refusal(sample, cal);
            if (refusal.empty()) break;
            ++redrawn;
            // The reason without the numbers, so that the summary groups them.
            std::string kind = refusal.substr(0, refusal.find_first_of("0123456789(:"));
            while (!kind.empty() && kind.back() == ' ') kind.pop_back();
            ++redraw_reasons[kind];
            if (tries >= 50) {
              throw std::runtime_error("50 cells in a row the robot cannot work in; last: " +
                                       refusal);
            }
          }
          t["sample"] = next_sample - 1;
        } catch (const std::exception& e) {
          draw_error = e.what();
        }
      }
      const std::string name = base + "/trial-" + std::to_string(i);
      const fs::path folder = fs::path(o.workspace) / name;
      std::optional<nlohmann::json> entry;
      try {
        if (!draw_error.empty()) throw std::runtime_error(draw_error);
        fs::create_directories(folder);
        SimTrialConfig cfg;
        cfg.scenario = sample.scenario;
        cfg.demo = sample.demo;
        cfg.demo.frames = o.frames;
        cfg.demo.write_labels = false;  // the simulator's segmentation: datasets only
        cfg.demo.close_again = true;
        cfg.speedup = o.speedup;
        cfg.quiet = true;
        cfg.second_look = !o.no_second_look;
        cfg.max_looks = o.max_looks;
        cfg.scenario_name = o.preset + " #" + std::to_string(i);
        cfg.seed = o.seed;
        const nlohmann::json j =
            run_simulated_trial(cfg, cal, cal_et, cal_er, folder, name, ws, &mutex);
        if (fs::exists(folder / "demo" / "ground_truth.json")) {
          entry = sim::index_entry(sample, "trial-" + std::to_string(i) + "/demo");
        }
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
        t["second_look"] = j["second_look"];
        t["opening_achieved_m"] = j["opening_achieved_m"];
      } catch (const std::exception& e) {
        // A trial that cannot even start is a recorded failure, never the end of the campaign.
        t["detection"] = false;
        t["robot_protection"] = false;
        t["open_close"] = false;
        t["success"] = false;
        t["comment"] = std::string("could not run: ") + e.what();
        t["peak_lateral_n"] = 0.0;
      }
      std::lock_guard lock(mutex);
      if (entry) {
        index_entries[i] = std::move(*entry);
        index["samples"] = nlohmann::json::array();
        for (const auto& [k, e] : index_entries) index["samples"].push_back(e);
        write_file_atomically(fs::path(o.workspace) / base / "index.json", index.dump(2) + "\n");
      }
      ++done;
      if (!o.json) {
        std::cerr << "campaign: trial " << i + 1 << "/" << o.trials << " (" << done << " done): "
                  << (t["success"].get<bool>() ? "success"
                                               : "failed - " + t["comment"].get<std::string>())
                  << "\n";
      }
      results[static_cast<std::size_t>(i)] = std::move(t);
    }
  };
  // What a trial's own try does not catch (the index not written: the disk full) ends the
  // campaign, as it did one trial at a time: the other threads take no new trial, and the error
  // is thrown once they have finished theirs.
  std::exception_ptr failure;
  const auto guarded = [&] {
    try {
      worker();
    } catch (...) {
      std::lock_guard lock(mutex);
      if (!failure) failure = std::current_exception();
      next_trial = o.trials;
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < jobs; ++k) pool.emplace_back(guarded);
  guarded();
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
  nlohmann::json trials = nlohmann::json::array();
  for (auto& t : results) {
    det += t["detection"].get<bool>() ? 1 : 0;
    prot += t["robot_protection"].get<bool>() ? 1 : 0;
    oc += t["open_close"].get<bool>() ? 1 : 0;
    full += t["success"].get<bool>() ? 1 : 0;
    if (t.contains("second_look") && t["second_look"]["looked"].get<bool>()) ++looked;
    if (t.contains("second_look") && t["second_look"]["looks"].get<int>() >= 2) ++third;
    if (t.contains("opening_achieved_m")) {
      if (t["opening_achieved_m"].get<double>() > 0.0)
        peaks.push_back(t["peak_lateral_n"].get<double>());
      t.erase("opening_achieved_m");
    }
    trials.push_back(std::move(t));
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
                                 {"second_looks", looked},
                                 {"third_looks", third},
                                 {"jobs", jobs},
                                 {"redraw_reasons", redraw_reasons}};
  if (o.json) {
    print_json(
        {{"preset", o.preset},
         {"seed", o.seed},
         {"folder", (fs::path(o.workspace) / base).string()},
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
            << "second looks (the camera moved in front of an unsure detection): " << looked
            << ", of which " << third << " looked a third time\n"
            << std::setprecision(1) << seconds << " s in all (" << jobs
            << (jobs == 1 ? " trial" : " trials") << " at a time)\n"
            << "trials and demonstrations in " << (fs::path(o.workspace) / base).string()
            << " (index.json: drawerctl eval detect --dataset there)\n";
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
  d->add_option("--fault", o->fault, "inject a fault: " + session::simulated_fault_list())
      ->capture_default_str();
  d->add_flag("--json", o->json, "print JSON");
  d->add_option("--max-looks", o->max_looks,
                "looks after the first at most, while the detection is not confident (0..2)")
      ->capture_default_str();
  d->add_flag("--no-second-look", o->no_second_look,
              "act on the first detection even when it is unsure (no second look from in front)");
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
  rn->add_option("--robot", ro->robot, "robot model: ur5 (CB3) or ur5e (e-Series)")
      ->capture_default_str();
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
  cp->add_option("--frames", c->frames,
                 "frames per demonstration (the detection benchmark's dataset has 20)")
      ->capture_default_str();
  cp->add_option("--workspace", c->workspace, "workspace folder for the logs")
      ->capture_default_str();
  cp->add_option("--jobs", c->jobs,
                 "trials at a time, each with a cell of its own (0: one per core, at most 4); "
                 "trial N gets the same cell whatever the number")
      ->capture_default_str();
  cp->add_flag("--json", c->json, "print JSON");
  cp->add_option("--max-looks", c->max_looks,
                 "looks after the first at most, while the detection is not confident (0..2)")
      ->capture_default_str();
  cp->add_flag("--no-second-look", c->no_second_look,
               "act on the first detection even when it is unsure (no second look from in front)");
  cp->callback([c, &exit_code] { exit_code = run_campaign(*c); });
}

}  // namespace drawerbench::cli
