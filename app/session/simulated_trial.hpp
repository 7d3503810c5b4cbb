#pragma once
// One simulated trial, step by step: the embedded cell with the robot at its capture pose, a
// simulated person's demonstration recorded through the robot's camera, detection, planning,
// execution through the same clients a real UR uses, and the thesis's three-phase judgement.
// `drawerctl demo` and `campaign` run the steps in one go; the drawerbench GUI runs them on its
// worker thread, one per operator click in step mode.

#include <Eigen/Geometry>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "app/session/trial_hooks.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/planning/trial_plan.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/sim_camera.hpp"
#include "core/vision/detector.hpp"
#include "core/workflow/trial_runner.hpp"
#include "core/workflow/workspace.hpp"

namespace drawerbench::sim {
class SimController;
}

namespace drawerbench::session {

// The faults a simulated trial can inject (safety tests and training): none, grasp-miss (the
// detected handle 3 cm too low), stuck (the drawer's friction 400 N, a door's 150 N m),
// connection-drop (the controller's RTDE and primary servers vanish 0.5 s into the opening),
// frame-loss (the verification camera delivers no frame), gripper-fault (the gripper reports an
// activation fault and does not move).
const std::vector<std::string>& simulated_faults();
// "none, grasp-miss, ... or gripper-fault", for help texts and errors.
std::string simulated_fault_list();
// InputError naming `field` (e.g. "--fault") and listing the faults when `fault` is not one.
void check_simulated_fault(const std::string& fault, const std::string& field);

struct SimulatedTrialConfig {
  sim::Scenario scenario;
  sim::DemoOptions demo;
  std::string fault = "none";
  double speedup = 5.0;
  std::string scenario_name;
  std::int64_t seed = 1;
  double calibration_s = 0.0;  // added to the trial's duration
  // The TCP-to-gripper transform the operator entered; default: measured in the cell (the
  // scenario's gripper mount, as thesis 5.3.2 measures it).
  std::optional<Eigen::Isometry3d> tcp_to_gripper;
  double lateral_limit_n = 40.0, axial_limit_n = 80.0;  // the force watchdog (TrialOptions)
  double waypoint_speed_m_s = 0.2;  // between the opening and closing waypoints (thesis: v = 0.2)
  // When the detector is unsure of what it saw (workflow::second_look_target), look again: move
  // the camera in front of the front and record the demonstration again from there.
  bool second_look = true;
  // Looks after the first, at most (0..2): when the second look's detection is still not
  // confident, a third looks at the front it saw (or its next plausible front).
  int max_looks = 2;
};

class SimulatedTrial {
 public:
  // folder: the trial's folder (calibration.json, demo/, model.json, force.csv, events.jsonl,
  // script.urscript); folder_name: its name in the workspace.
  SimulatedTrial(SimulatedTrialConfig config, calibration::CalibrationFile calibration,
                 double calibration_error_m, double calibration_error_deg,
                 std::filesystem::path folder, std::string folder_name, TrialHooks hooks = {});
  ~SimulatedTrial();
  SimulatedTrial(const SimulatedTrial&) = delete;
  SimulatedTrial& operator=(const SimulatedTrial&) = delete;

  // The steps, in this order. Each logs its events to the trial's events.jsonl.
  void start_cell();  // "go to capture pose": the cell up, the robot at its recording pose
  void record();      // the simulated person opens (and closes) the part
  void detect();      // the detector on the recording; judged against the ground truth
  // The second look, after detect() and before plan(): when the model is not good to act on as
  // seen (workflow::second_look_targets) and a view of the front straight on is feasible
  // (planning::plan_viewpoint; else the next plausible front's), the robot moves there, the
  // person demonstrates again (recorded to second-look/) and the detector runs on it; the model
  // acted on is then the better one (workflow::prefer_second_look). While that is not a
  // confident drawer or door, a third look (third-look/) aims at what the second saw. Every
  // look's model is kept (model-first-look.json, model-second-look.json, ...), model.json is the
  // one acted on. Returns whether the robot looked again. Every step is logged.
  bool look_again();
  // The opening and step the next plan() uses (defaults: the demonstration's, 5 cm / 5 deg).
  void set_plan_adjustments(const PlanAdjustments& adjustments);
  void plan();     // plan_from_model; a refusal is kept, not thrown
  void execute();  // TrialRunner::run when the plan is feasible
  // Judges the three phases, adds the trial to the workspace and returns drawerctl demo's JSON.
  nlohmann::json finish(workflow::Workspace& workspace);

  // What the steps produced so far.
  const sim::Scenario& scenario() const;
  const calibration::CalibrationFile& calibration() const;
  const sim::SimController* controller() const;  // after start_cell
  std::filesystem::path folder() const;
  std::filesystem::path demo_dir() const;  // the recording the model acted on came from
  // Why a second look was wanted ("" when not), and what came of it ("" when not wanted).
  const std::string& second_look_reason() const;
  const std::string& second_look_outcome() const;
  bool recorded() const;
  const std::optional<vision::DetectionResult>& model() const;
  bool detection_ok() const;
  double centre_error_m() const;
  const std::optional<planning::TrialPlan>& trial_plan() const;
  const std::string& plan_refusal() const;  // empty when feasible
  const std::optional<workflow::TrialResult>& result() const;
  Eigen::Isometry3d capture_T_B_T() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drawerbench::session
