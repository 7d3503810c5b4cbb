#pragma once
// How a caller (drawerctl, the GUI's worker) follows and steers a trial's execution, and the
// runner options made from it: shared by SimulatedTrial and RobotTrial.

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "core/vision/detector.hpp"
#include "core/workflow/trial_runner.hpp"

namespace drawerbench::session {

// How the caller follows and steers the execution (all optional).
struct TrialHooks {
  std::function<void(const std::string&)> progress;  // every event, as a line
  bool step_through = false;                         // each motion waits for go
  std::function<bool(workflow::TrialStep)> go;       // false: abort
  // Or (see TrialOptions::go_ready): asked while the robot stays watched; nullopt: not yet.
  std::function<std::optional<bool>(workflow::TrialStep)> go_ready;
  const std::atomic<bool>* stop = nullptr;  // set from any thread: stop at once
  std::function<void(const workflow::RobotSample&, const robot::ForceLogSample&)> on_sample;
  std::function<void(workflow::TrialStep)> step_started;  // just before each execution step
};

// What the operator may change before the plan step (the Trajectory panel, drawerctl plan's
// options): the opening length (default: the demonstration's largest opening minus a margin)
// and the waypoint step, for drawers; the door's angle and angle step for doors.
// And which of the detection's hypotheses the operator accepted in place of the detector's
// choice (the Model panel's Accept), if any.
struct PlanAdjustments {
  std::optional<double> opening_m;
  double step_m = 0.05;
  std::optional<double> door_opening_rad;
  double door_step_rad = 5.0 * 3.14159265358979323846 / 180.0;
  std::optional<int> accepted_hypothesis;
};

// Makes `model` the accepted hypothesis's model (vision::accept_hypothesis) when one is set and
// not accepted already; true when the model changed. std::invalid_argument naming the index
// when that hypothesis cannot be accepted.
bool apply_accepted_hypothesis(const PlanAdjustments& adjustments, vision::DetectionResult& model);

// The runner's options: the hooks (step_started reported in auto mode too), the trial folder,
// the watchdog's limits. progress is left to the caller (it may add to the hooks' own).
workflow::TrialOptions trial_options(const TrialHooks& hooks, const std::filesystem::path& folder,
                                     double lateral_limit_n, double axial_limit_n);

}  // namespace drawerbench::session
