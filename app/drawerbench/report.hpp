#pragma once
// Report exports: a trial report PDF (the model, the calibration used, the plan, the
// three-phase result, the force plot, the statistics) and the workspace's trials as a campaign
// table (CSV, the thesis's table 6.1 columns).

#include <QString>
#include <optional>
#include <vector>

#include "app/drawerbench/trial_worker.hpp"
#include "core/workflow/workspace.hpp"

namespace drawerbench::widgets {
class ForcePlot;
}

namespace drawerbench::app {

struct TrialReport {
  QString summary_json;  // drawerctl demo's JSON (session::SimulatedTrial::finish)
  TrialSettings settings;
  QString model, calibration, tcp_to_gripper;  // panel summaries
  std::optional<PlanView> plan;
  QString trial_folder;
  widgets::ForcePlot* plot = nullptr;  // drawn into the PDF when set
};

// "" or the error naming the file. The PDF is written to a temporary file and renamed, so a
// failed export leaves no half-written report.
QString write_trial_report(const QString& path, const TrialReport& report);
QString write_campaign_table(const QString& path,
                             const std::vector<workflow::Workspace::TrialRow>& trials);

}  // namespace drawerbench::app
