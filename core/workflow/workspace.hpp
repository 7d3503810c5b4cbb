#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;

namespace drawerbench::workflow {

// A workspace folder (docs/formats.md, "Workspace"): workbench.sqlite indexes what the folder
// holds; the files themselves are the records (calibration/*.json, demos/, models/, trials/).
// The schema is versioned; a newer database than this build knows is refused.
class Workspace {
 public:
  static constexpr int kSchemaVersion = 1;

  // Opens or creates the folder and its database. Throws InputError naming the folder when it
  // cannot be created or the database is unreadable or too new.
  explicit Workspace(std::filesystem::path folder);
  ~Workspace();
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  const std::filesystem::path& folder() const { return folder_; }
  // A name for a new record inside the folder, relative to it: "<kind>/<UTC time><suffix>
  // <extension>" (the time with '-' for ':', so it is a valid file name everywhere), with "-2",
  // "-3", ... appended when it exists already.
  std::string new_entry(const std::string& kind, const std::string& suffix = {},
                        const std::string& extension = {}) const;

  struct CalibrationRow {
    std::int64_t id = 0;
    std::string created_utc;
    std::string file;  // relative to the folder
    std::string method;
    double reprojection_px = 0.0;
    std::int64_t samples = 0;
    bool usable = false;
    std::string problems;  // why it must not be used ("" when usable), one per line
  };
  // Records a calibration file (already written inside the folder); returns its id.
  std::int64_t add_calibration(const CalibrationRow& row);
  std::vector<CalibrationRow> calibrations() const;
  // The newest calibration marked usable.
  std::optional<CalibrationRow> latest_usable_calibration() const;

  // One trial: the thesis's three phases, what was achieved, the forces, where its files are.
  struct TrialRow {
    std::int64_t id = 0;
    std::string created_utc;
    std::string folder;    // relative to the workspace folder
    std::string scenario;  // simulated trials: the scenario and its seed
    std::int64_t seed = -1;
    bool detection = false, robot_protection = false, open_close = false;
    double opening_m = 0.0, peak_lateral_n = 0.0, rms_lateral_n = 0.0, duration_s = 0.0;
    std::string comment;
  };
  std::int64_t add_trial(const TrialRow& row);
  std::vector<TrialRow> trials() const;

 private:
  void exec(const char* sql) const;
  std::filesystem::path folder_;
  sqlite3* db_ = nullptr;
};

}  // namespace drawerbench::workflow
