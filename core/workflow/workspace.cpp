#include "core/workflow/workspace.hpp"

#include <sqlite3.h>

#include <chrono>
#include <ctime>

#include "core/common/input_error.hpp"

namespace drawerbench::workflow {

namespace {

class Statement {
 public:
  Statement(sqlite3* db, const char* sql, const std::string& where) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      throw InputError(where, "", std::string("database error: ") + sqlite3_errmsg(db),
                       "the workspace database may be damaged; move it away to start a new one");
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  sqlite3_stmt* get() const { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

std::string text(sqlite3_stmt* s, int col) {
  const unsigned char* t = sqlite3_column_text(s, col);
  return t == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(t));
}

}  // namespace

Workspace::Workspace(std::filesystem::path folder) : folder_(std::move(folder)) {
  std::error_code ec;
  std::filesystem::create_directories(folder_, ec);
  if (ec || !std::filesystem::is_directory(folder_)) {
    throw InputError(folder_.string(), "", "cannot create the workspace folder: " + ec.message(),
                     "give a writable folder with --workspace");
  }
  const std::filesystem::path db = folder_ / "workbench.sqlite";
  if (sqlite3_open_v2(db.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string msg = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(db.string(), "", "cannot open the workspace database: " + msg,
                     "check the folder's permissions");
  }
  sqlite3_busy_timeout(db_, 2000);
  int version = 0;
  try {
    Statement s(db_, "PRAGMA user_version", db.string());
    if (sqlite3_step(s.get()) == SQLITE_ROW) version = sqlite3_column_int(s.get(), 0);
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
  if (version > kSchemaVersion) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(db.string(), "user_version",
                     "schema version " + std::to_string(version) + " is newer than this build's " +
                         std::to_string(kSchemaVersion),
                     "update DrawerBench or use another workspace");
  }
  exec("PRAGMA journal_mode=WAL");
  exec(
      "CREATE TABLE IF NOT EXISTS calibrations (id INTEGER PRIMARY KEY AUTOINCREMENT, created_utc "
      "TEXT NOT NULL, file TEXT NOT NULL, method TEXT, reprojection_px REAL, samples INTEGER, "
      "usable INTEGER NOT NULL, problems TEXT);"
      "CREATE TABLE IF NOT EXISTS demonstrations (id INTEGER PRIMARY KEY AUTOINCREMENT, "
      "created_utc TEXT NOT NULL, folder TEXT NOT NULL, frames INTEGER, source TEXT);"
      "CREATE TABLE IF NOT EXISTS models (id INTEGER PRIMARY KEY AUTOINCREMENT, created_utc TEXT "
      "NOT NULL, file TEXT NOT NULL, demonstration_id INTEGER, class TEXT, confidence REAL);"
      "CREATE TABLE IF NOT EXISTS trials (id INTEGER PRIMARY KEY AUTOINCREMENT, created_utc TEXT "
      "NOT NULL, folder TEXT NOT NULL, scenario TEXT, seed INTEGER, detection INTEGER, "
      "robot_protection INTEGER, open_close INTEGER, opening_m REAL, peak_lateral_n REAL, "
      "rms_lateral_n REAL, duration_s REAL, comment TEXT);");
  exec("PRAGMA user_version = 1");
}

Workspace::~Workspace() { sqlite3_close(db_); }

std::string Workspace::new_entry(const std::string& kind, const std::string& suffix,
                                 const std::string& extension) const {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H-%M-%SZ", &tm);
  const std::string stem = kind + "/" + buf + suffix;
  std::string name = stem + extension;
  for (int i = 2; std::filesystem::exists(folder_ / name); ++i) {
    name = stem + "-" + std::to_string(i) + extension;
  }
  return name;
}

void Workspace::exec(const char* sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err != nullptr ? err : "unknown error";
    sqlite3_free(err);
    throw InputError((folder_ / "workbench.sqlite").string(), "", "database error: " + msg,
                     "the workspace database may be damaged; move it away to start a new one");
  }
}

std::int64_t Workspace::add_calibration(const CalibrationRow& r) {
  const std::string where = (folder_ / "workbench.sqlite").string();
  Statement s(db_,
              "INSERT INTO calibrations (created_utc, file, method, reprojection_px, samples, "
              "usable, problems) VALUES (?, ?, ?, ?, ?, ?, ?)",
              where);
  sqlite3_bind_text(s.get(), 1, r.created_utc.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.get(), 2, r.file.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.get(), 3, r.method.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_double(s.get(), 4, r.reprojection_px);
  sqlite3_bind_int64(s.get(), 5, r.samples);
  sqlite3_bind_int(s.get(), 6, r.usable ? 1 : 0);
  sqlite3_bind_text(s.get(), 7, r.problems.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(s.get()) != SQLITE_DONE) {
    throw InputError(where, "calibrations", std::string("insert failed: ") + sqlite3_errmsg(db_),
                     "check the free disk space and permissions");
  }
  return sqlite3_last_insert_rowid(db_);
}

std::vector<Workspace::CalibrationRow> Workspace::calibrations() const {
  Statement s(
      db_,
      "SELECT id, created_utc, file, method, reprojection_px, samples, usable, problems FROM "
      "calibrations ORDER BY id",
      (folder_ / "workbench.sqlite").string());
  std::vector<CalibrationRow> rows;
  while (sqlite3_step(s.get()) == SQLITE_ROW) {
    CalibrationRow r;
    r.id = sqlite3_column_int64(s.get(), 0);
    r.created_utc = text(s.get(), 1);
    r.file = text(s.get(), 2);
    r.method = text(s.get(), 3);
    r.reprojection_px = sqlite3_column_double(s.get(), 4);
    r.samples = sqlite3_column_int64(s.get(), 5);
    r.usable = sqlite3_column_int(s.get(), 6) != 0;
    r.problems = text(s.get(), 7);
    rows.push_back(r);
  }
  return rows;
}

std::int64_t Workspace::add_trial(const TrialRow& r) {
  const std::string where = (folder_ / "workbench.sqlite").string();
  Statement s(
      db_,
      "INSERT INTO trials (created_utc, folder, scenario, seed, detection, robot_protection, "
      "open_close, opening_m, peak_lateral_n, rms_lateral_n, duration_s, comment) VALUES "
      "(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
      where);
  sqlite3_bind_text(s.get(), 1, r.created_utc.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.get(), 2, r.folder.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.get(), 3, r.scenario.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(s.get(), 4, r.seed);
  sqlite3_bind_int(s.get(), 5, r.detection ? 1 : 0);
  sqlite3_bind_int(s.get(), 6, r.robot_protection ? 1 : 0);
  sqlite3_bind_int(s.get(), 7, r.open_close ? 1 : 0);
  sqlite3_bind_double(s.get(), 8, r.opening_m);
  sqlite3_bind_double(s.get(), 9, r.peak_lateral_n);
  sqlite3_bind_double(s.get(), 10, r.rms_lateral_n);
  sqlite3_bind_double(s.get(), 11, r.duration_s);
  sqlite3_bind_text(s.get(), 12, r.comment.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(s.get()) != SQLITE_DONE) {
    throw InputError(where, "trials", std::string("insert failed: ") + sqlite3_errmsg(db_),
                     "check the free disk space and permissions");
  }
  return sqlite3_last_insert_rowid(db_);
}

std::vector<Workspace::TrialRow> Workspace::trials() const {
  Statement s(
      db_,
      "SELECT id, created_utc, folder, scenario, seed, detection, robot_protection, "
      "open_close, opening_m, peak_lateral_n, rms_lateral_n, duration_s, comment FROM trials "
      "ORDER BY id",
      (folder_ / "workbench.sqlite").string());
  std::vector<TrialRow> rows;
  while (sqlite3_step(s.get()) == SQLITE_ROW) {
    TrialRow r;
    r.id = sqlite3_column_int64(s.get(), 0);
    r.created_utc = text(s.get(), 1);
    r.folder = text(s.get(), 2);
    r.scenario = text(s.get(), 3);
    r.seed = sqlite3_column_int64(s.get(), 4);
    r.detection = sqlite3_column_int(s.get(), 5) != 0;
    r.robot_protection = sqlite3_column_int(s.get(), 6) != 0;
    r.open_close = sqlite3_column_int(s.get(), 7) != 0;
    r.opening_m = sqlite3_column_double(s.get(), 8);
    r.peak_lateral_n = sqlite3_column_double(s.get(), 9);
    r.rms_lateral_n = sqlite3_column_double(s.get(), 10);
    r.duration_s = sqlite3_column_double(s.get(), 11);
    r.comment = text(s.get(), 12);
    rows.push_back(r);
  }
  return rows;
}

std::optional<Workspace::CalibrationRow> Workspace::latest_usable_calibration() const {
  std::optional<CalibrationRow> best;
  for (const auto& r : calibrations()) {
    if (r.usable) best = r;
  }
  return best;
}

}  // namespace drawerbench::workflow
