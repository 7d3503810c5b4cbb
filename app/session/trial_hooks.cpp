#include "app/session/trial_hooks.hpp"

namespace drawerbench::session {

bool apply_accepted_hypothesis(const PlanAdjustments& adjustments, vision::DetectionResult& model) {
  if (!adjustments.accepted_hypothesis) return false;
  if (*adjustments.accepted_hypothesis == model.accepted_hypothesis) return false;
  model = vision::accept_hypothesis(model, *adjustments.accepted_hypothesis);
  return true;
}

workflow::TrialOptions trial_options(const TrialHooks& hooks, const std::filesystem::path& folder,
                                     double lateral_limit_n, double axial_limit_n) {
  workflow::TrialOptions to;
  to.folder = folder;
  to.step_through = hooks.step_through;
  to.stop = hooks.stop;
  to.on_sample = hooks.on_sample;
  to.lateral_limit_n = lateral_limit_n;
  to.axial_limit_n = axial_limit_n;
  auto go = hooks.go;
  auto go_ready = hooks.go_ready;
  auto started = hooks.step_started;
  if (go_ready) {
    to.go_ready = [go_ready, started](workflow::TrialStep s) {
      const std::optional<bool> d = go_ready(s);
      if (d && *d && started) started(s);
      return d;
    };
  }
  to.go = [go, started](workflow::TrialStep s) {
    const bool ok = go ? go(s) : true;
    if (ok && started) started(s);
    return ok;
  };
  // In auto mode the runner asks nobody; go through the gate anyway so that step_started
  // reports every step.
  if (!to.step_through && started) {
    to.step_through = true;
    to.go_ready = nullptr;
    to.go = [started](workflow::TrialStep s) {
      started(s);
      return true;
    };
  }
  return to;
}

}  // namespace drawerbench::session
