#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <thread>

#include "core/common/input_error.hpp"
#include "core/geometry/rotation.hpp"
#include "core/robot/force_log.hpp"

using namespace drawerbench;
using geometry::UrPose;
using robot::ForceLog;
using robot::ForceLogFormat;
using robot::ForceLogSample;
using robot::ForceLogWriter;
using robot::ForceLogWriterOptions;
using robot::Wrench;

namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Isometry3d make(const Eigen::Vector3d& t,
                       const Eigen::Matrix3d& r = Eigen::Matrix3d::Identity()) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = r;
  out.translation() = t;
  return out;
}

Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }
Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }

void expect_wrench(const Wrench& got, const Wrench& want) {
  for (std::size_t k = 0; k < 6; ++k) EXPECT_NEAR(got[k], want[k], 1e-12) << "component " << k;
}

// A fresh directory per test, removed afterwards.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name)
      : path(std::filesystem::temp_directory_path() /
             ("drawerbench_force_log_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

ForceLogWriterOptions options() {
  ForceLogWriterOptions o;
  o.source = "test source, \"quoted\"";
  o.nominal_rate_hz = 500.0;
  o.sensor_mount = robot::T_T_S(make({0.0, 0.0, 0.0375}));
  o.task_frame = robot::T_B_K(make({0.6, -0.1, 0.3}, rot_z(kPi / 2)));
  return o;
}

ForceLogSample sample(int i, const std::string& phase) {
  ForceLogSample s;
  s.host_time_s = 1714564800.0 + i * 0.002;
  s.source_time_s = 12.5 + i * 0.002;
  s.phase = phase;
  s.wrench_sensor = {0.1 * i, -0.2, 3.0 + 1e-7 * i, 0.01, -0.02 * i, 1.0 / 3.0};
  if (i % 3 != 0) s.wrench_task = Wrench{1.0, 2.0 * i, 3.0, -0.5, 0.25, 1e-9};
  if (i % 4 != 0) s.tcp_pose = UrPose{0.4, -0.2 + 0.001 * i, 0.3, 0.0, kPi, 0.0};
  return s;
}

std::string error_of(const std::filesystem::path& p) {
  try {
    robot::read_force_log(p);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError for " << p;
  return {};
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

// --- the wrench transformation, by hand ------------------------------------------------------

TEST(WrenchInTaskFrame, IdentityFramesLeaveTheWrenchAlone) {
  const Wrench w{1, 2, 3, 4, 5, 6};
  expect_wrench(robot::wrench_in_task_frame(w, geometry::T_B_T(), robot::T_T_S(), robot::T_B_K()),
                w);
}

TEST(WrenchInTaskFrame, RotatedTaskFrameRotatesForcesAndMoments) {
  // K is turned +90 deg about z against S: S's x is K's -y, S's y is K's x.
  const robot::T_B_K task(make({0, 0, 0}, rot_z(kPi / 2)));
  expect_wrench(
      robot::wrench_in_task_frame({1, 0, 0, 0, 2, 0}, geometry::T_B_T(), robot::T_T_S(), task),
      {0, -1, 0, 2, 0, 0});
}

TEST(WrenchInTaskFrame, ForceAwayFromTheTaskOriginAddsItsLever) {
  // The sensor 0.1 m above K's origin, pushed along x with 1 N: about K's origin that is a
  // moment r x f = (0, 0, 0.1) x (1, 0, 0) = (0, 0.1, 0).
  const robot::T_T_S mount(make({0, 0, 0.1}));
  expect_wrench(
      robot::wrench_in_task_frame({1, 0, 0, 0, 0, 0}, geometry::T_B_T(), mount, robot::T_B_K()),
      {1, 0, 0, 0, 0.1, 0});
}

TEST(WrenchInTaskFrame, ToolPointingDownWithMountAndOffsetTaskFrame) {
  // TCP at (0.5, 0, 0.3), turned 180 deg about x (tool z points down); sensor 0.05 m along the
  // tool's z, so at (0.5, 0, 0.25) in B with R_B_S = diag(1, -1, -1). K at (0.5, 0.2, 0.25),
  // aligned with B. f_S = (0, 0, 10) N is -10 N along z in B and K; m_S = (0, 0, 0.5) is
  // (0, 0, -0.5). The sensor sits at (0, -0.2, 0) from K's origin, so the force adds
  // (0, -0.2, 0) x (0, 0, -10) = (2, 0, 0).
  const geometry::T_B_T tcp(make({0.5, 0, 0.3}, rot_x(kPi)));
  const robot::T_T_S mount(make({0, 0, 0.05}));
  const robot::T_B_K task(make({0.5, 0.2, 0.25}));
  expect_wrench(robot::wrench_in_task_frame({0, 0, 10, 0, 0, 0.5}, tcp, mount, task),
                {0, 0, -10, 2, 0, -0.5});
}

TEST(WrenchInTaskFrame, MovingTheTaskFrameAlongTheForceLeavesTheMoment) {
  // The lever of a force along its own line of action is zero.
  const robot::T_B_K task(make({0, 0, -2.0}));
  expect_wrench(robot::wrench_in_task_frame({0, 0, 5, 0.1, 0.2, 0.3}, geometry::T_B_T(),
                                            robot::T_T_S(), task),
                {0, 0, 5, 0.1, 0.2, 0.3});
}

// --- writing and reading ---------------------------------------------------------------------

TEST(ForceLog, RoundTripKeepsEverySampleExactly) {
  TempDir dir("roundtrip");
  const auto path = dir.path / "log.csv";
  std::vector<ForceLogSample> written;
  {
    ForceLogWriter w(path, options());
    const std::vector<std::string> phases = {"approach", "grasp, then \"pull\"", " open ", ""};
    for (int i = 0; i < 40; ++i) {
      written.push_back(sample(i, phases[static_cast<std::size_t>(i / 10)]));
      w.write(written.back());
    }
    EXPECT_EQ(w.samples_written(), 40u);
    w.close();
  }
  const ForceLog log = robot::read_force_log(path);
  EXPECT_EQ(log.format, ForceLogFormat::kDrawerBench);
  EXPECT_EQ(log.version, robot::kForceLogVersion);
  EXPECT_EQ(log.source, "test source, \"quoted\"");
  EXPECT_EQ(log.nominal_rate_hz, 500.0);
  EXPECT_FALSE(log.rate_assumed);
  EXPECT_EQ(log.start_time.size(), std::string("2024-05-01T12:00:00.000000Z").size());
  EXPECT_TRUE(log.columns.host_time && log.columns.source_time && log.columns.phase &&
              log.columns.wrench_sensor && log.columns.wrench_task && log.columns.tcp_pose);
  EXPECT_TRUE(log.warnings.empty());
  ASSERT_TRUE(log.sensor_mount);
  EXPECT_TRUE(log.sensor_mount->isometry().isApprox(options().sensor_mount.isometry(), 1e-12));
  ASSERT_TRUE(log.task_frame);
  EXPECT_TRUE(log.task_frame->isometry().isApprox(options().task_frame->isometry(), 1e-12));
  ASSERT_EQ(log.samples.size(), written.size());
  for (std::size_t i = 0; i < written.size(); ++i) EXPECT_EQ(log.samples[i], written[i]) << i;
}

TEST(ForceLog, SourceSamplesGetTheTaskFrameWrenchAndThePhase) {
  TempDir dir("source");
  const auto path = dir.path / "log.csv";
  const UrPose tcp{0.5, 0.0, 0.3, kPi, 0.0, 0.0};
  robot::ForceSample s;
  s.host_time_s = 1.0e9;
  s.source_time_s = 3.0;
  s.wrench = {0, 0, 10, 0, 0, 0.5};
  {
    ForceLogWriterOptions o = options();
    o.sensor_mount = robot::T_T_S(make({0, 0, 0.05}));
    o.task_frame = robot::T_B_K(make({0.5, 0.2, 0.25}));
    ForceLogWriter w(path, o);
    w.set_phase("open");
    w.write(s, tcp);
    w.write(s, std::nullopt);  // no pose: no task-frame wrench either
  }
  const ForceLog log = robot::read_force_log(path);
  ASSERT_EQ(log.samples.size(), 2u);
  EXPECT_EQ(log.samples[0].phase, "open");
  EXPECT_EQ(log.samples[0].tcp_pose, tcp);
  ASSERT_TRUE(log.samples[0].wrench_task);
  expect_wrench(*log.samples[0].wrench_task, {0, 0, -10, 2, 0, -0.5});
  EXPECT_FALSE(log.samples[1].wrench_task);
  EXPECT_FALSE(log.samples[1].tcp_pose);
}

TEST(ForceLog, HeaderStatesFormatUnitsFramesSourceAndStart) {
  TempDir dir("header");
  const auto path = dir.path / "log.csv";
  { ForceLogWriter w(path, options()); }
  const std::string text = slurp(path);
  EXPECT_TRUE(text.starts_with("# format: drawerbench-force-log\n# version: 1\n")) << text;
  for (const char* part :
       {"# source: test source", "# start_time: ", "# units: ", "# frame S: ", "# frame K: ",
        "# frame B: ", "# sensor_mount_T_T_S: p[", "\nhost_time_s,source_time_s,phase,Fx_S,"}) {
    EXPECT_TRUE(contains(text, part)) << part << "\n" << text;
  }
}

TEST(ForceLog, OpenRefusesAnExistingFileAndAMissingDirectory) {
  TempDir dir("open");
  const auto path = dir.path / "log.csv";
  spit(path, "precious\n");
  try {
    ForceLogWriter w(path, options());
    ADD_FAILURE() << "opened an existing file";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), path.string())) << e.what();
    EXPECT_TRUE(contains(e.what(), "already exists")) << e.what();
  }
  EXPECT_EQ(slurp(path), "precious\n");
  {
    ForceLogWriterOptions o = options();
    o.overwrite = true;
    ForceLogWriter w(path, o);
    w.write(sample(1, "x"));
  }
  EXPECT_EQ(robot::read_force_log(path).samples.size(), 1u);

  const auto nowhere = dir.path / "missing" / "log.csv";
  try {
    ForceLogWriter w(nowhere, options());
    ADD_FAILURE() << "opened a file in a missing directory";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), nowhere.string())) << e.what();
    EXPECT_TRUE(contains(e.what(), "does not exist")) << e.what();
  }
  ForceLogWriterOptions bad = options();
  bad.flush_interval = std::chrono::milliseconds(1500);
  EXPECT_THROW(ForceLogWriter(dir.path / "b.csv", bad), std::invalid_argument);
}

TEST(ForceLog, WriteRejectsWhatTheFormatCannotHold) {
  TempDir dir("reject");
  ForceLogWriter w(dir.path / "log.csv", options());
  ForceLogSample s = sample(1, "two\nlines");
  EXPECT_THROW(w.write(s), std::invalid_argument);
  s = sample(1, "ok");
  s.wrench_sensor[2] = std::nan("");
  EXPECT_THROW(w.write(s), std::invalid_argument);
  EXPECT_EQ(w.samples_written(), 0u);
  w.close();
  EXPECT_THROW(w.write(sample(1, "ok")), std::runtime_error);
}

TEST(ForceLog, PhaseChangeFlushesThePreviousPhase) {
  // With a 1 s flush interval the background flush is unlikely to have run yet; the rows of
  // "approach" must still be on disk as soon as the first "grasp" row is written.
  TempDir dir("phase");
  const auto path = dir.path / "log.csv";
  ForceLogWriterOptions o = options();
  o.flush_interval = std::chrono::milliseconds(1000);
  ForceLogWriter w(path, o);
  for (int i = 0; i < 5; ++i) w.write(sample(i, "approach"));
  w.write(sample(5, "grasp"));
  const ForceLog log = robot::read_force_log(path);
  ASSERT_GE(log.samples.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(log.samples[static_cast<std::size_t>(i)].phase, "approach");
}

TEST(ForceLog, KilledWriterLeavesAWellFormedPrefixMissingAtMostAboutOneSecond) {
  TempDir dir("crash");
  const auto path = dir.path / "log.csv";
  int progress[2];
  ASSERT_EQ(::pipe(progress), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The child: writes samples without end and reports every 10th through the pipe. It never
    // returns into the test framework.
    ::close(progress[0]);
    try {
      ForceLogWriter w(path, options());
      for (std::uint64_t i = 0;; ++i) {
        ForceLogSample s = sample(static_cast<int>(i % 1000), i < 50 ? "approach" : "open");
        s.source_time_s = static_cast<double>(i);  // the row's index, to check the prefix
        w.write(s);
        if ((i + 1) % 10 == 0) {
          const std::uint64_t count = i + 1;
          if (::write(progress[1], &count, sizeof count) != sizeof count) ::_exit(4);
        }
        // About 100 Hz, the FT 300's rate: 64 KiB of stdio buffer then hold more than two seconds
        // of rows, so only the writer's own flushing keeps the file current.
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    } catch (...) {
      ::_exit(3);
    }
  }
  ::close(progress[1]);
  // Kills and reaps the child when an assertion leaves the test early. Only ever a positive pid:
  // kill(-1, ...) would signal every process of the user.
  struct Reaper {
    pid_t pid;
    ~Reaper() {
      if (pid <= 0) return;
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  } reaper{child};

  using Clock = std::chrono::steady_clock;
  std::vector<std::pair<Clock::time_point, std::uint64_t>> reports;
  const auto start = Clock::now();
  while (Clock::now() - start < std::chrono::milliseconds(2500)) {
    std::uint64_t count = 0;
    const ssize_t n = ::read(progress[0], &count, sizeof count);
    ASSERT_EQ(n, static_cast<ssize_t>(sizeof count)) << "the child stopped reporting";
    reports.emplace_back(Clock::now(), count);
  }
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  const auto killed = Clock::now();
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  reaper.pid = 0;  // reaped
  ::close(progress[0]);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "child status " << status;

  // What the child had written 1.5 s before the kill (the 1 s promise plus scheduling slack on
  // a loaded machine) must be in the file.
  std::uint64_t must_have = 0;
  for (const auto& [when, count] : reports) {
    if (when <= killed - std::chrono::milliseconds(1500)) must_have = count;
  }
  ASSERT_GT(must_have, 0u) << "the child reported nothing in its first second";

  const ForceLog log = robot::read_force_log(path);  // well-formed: no exception
  EXPECT_GE(log.samples.size(), must_have);
  EXPECT_LE(log.samples.size(), reports.back().second + 100);
  for (std::size_t i = 0; i < log.samples.size(); ++i) {
    ASSERT_EQ(log.samples[i].source_time_s, static_cast<double>(i)) << "row " << i;
  }
  for (const auto& warning : log.warnings) {
    EXPECT_TRUE(contains(warning, "partial last line")) << warning;
  }
}

// --- import: bad files -----------------------------------------------------------------------

TEST(ForceLog, PartialLastLineIsDroppedWithAWarning) {
  TempDir dir("partial");
  const auto path = dir.path / "log.csv";
  {
    ForceLogWriter w(path, options());
    for (int i = 0; i < 5; ++i) w.write(sample(i, "open"));
  }
  std::string text = slurp(path);
  text.resize(text.size() - 7);  // a crash inside the last row
  spit(path, text);
  const ForceLog log = robot::read_force_log(path);
  EXPECT_EQ(log.samples.size(), 4u);
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_TRUE(contains(log.warnings[0], "partial last line")) << log.warnings[0];
}

TEST(ForceLog, MalformedLinesAndHeadersAreErrorsNamingFileLineAndColumn) {
  TempDir dir("bad");
  const auto good = dir.path / "good.csv";
  {
    ForceLogWriter w(good, options());
    for (int i = 1; i < 6; ++i) w.write(sample(i, "open"));
  }
  const std::string text = slurp(good);
  std::vector<std::string> lines;
  {
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  const std::size_t header_row = [&] {
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (lines[i].starts_with("host_time_s")) return i;
    }
    return std::size_t{0};
  }();
  ASSERT_GT(header_row, 0u);
  auto with = [&](std::size_t index, const std::string& line) {
    std::string out;
    for (std::size_t i = 0; i < lines.size(); ++i) out += (i == index ? line : lines[i]) + "\n";
    return out;
  };
  const auto bad = dir.path / "bad.csv";
  const std::string bad_line = std::to_string(header_row + 3);  // 1-based: the second row

  // A number that is not one, in the middle of the file.
  std::string row = lines[header_row + 2];
  const std::size_t fz = [&] {
    std::size_t pos = 0;
    for (int k = 0; k < 5; ++k) pos = row.find(',', pos) + 1;  // start of column 6 (Fz_S)
    return pos;
  }();
  row.replace(fz, row.find(',', fz) - fz, "3.0x");
  spit(bad, with(header_row + 2, row));
  std::string e = error_of(bad);
  EXPECT_TRUE(contains(e, bad.string() + ":" + bad_line)) << e;
  EXPECT_TRUE(contains(e, "column 6 (Fz_S)")) << e;
  EXPECT_TRUE(contains(e, "'3.0x'")) << e;
  EXPECT_TRUE(contains(e, "fix:")) << e;

  // A row with a column missing.
  spit(bad,
       with(header_row + 2, lines[header_row + 2].substr(0, lines[header_row + 2].rfind(','))));
  e = error_of(bad);
  EXPECT_TRUE(contains(e, ":" + bad_line + ": 20 columns, expected 21")) << e;

  // Half a group: three of the task-frame columns empty.
  row = lines[header_row + 2];
  {
    std::vector<std::string> cells;
    std::istringstream in(row);
    for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 21u);
    cells[9] = cells[10] = cells[11] = "";
    row.clear();
    for (std::size_t k = 0; k < cells.size(); ++k) row += (k ? "," : "") + cells[k];
  }
  spit(bad, with(header_row + 2, row));
  e = error_of(bad);
  EXPECT_TRUE(contains(e, "column 10 (Fx_K)")) << e;
  EXPECT_TRUE(contains(e, "all empty")) << e;

  // A newer format version.
  spit(bad, with(1, "# version: 2"));
  e = error_of(bad);
  EXPECT_TRUE(contains(e, bad.string() + ":2")) << e;
  EXPECT_TRUE(contains(e, "newer")) << e;

  // A renamed column.
  std::string header = lines[header_row];
  header.replace(header.find("Fz_S"), 4, "Fz");
  spit(bad, with(header_row, header));
  e = error_of(bad);
  EXPECT_TRUE(contains(e, "column 6 of the header row is 'Fz', expected 'Fz_S'")) << e;

  // An unterminated quote in the middle.
  row = lines[header_row + 2];
  row.replace(row.find(",open,"), 6, ",\"open,");
  spit(bad, with(header_row + 2, row));
  e = error_of(bad);
  EXPECT_TRUE(contains(e, ":" + bad_line + ": column 3")) << e;

  // Something else entirely, an empty file, no file.
  spit(bad, "time,force\n1,2\n");
  e = error_of(bad);
  EXPECT_TRUE(contains(e, "neither a DrawerBench force log nor an FT 300 recording")) << e;
  spit(bad, "");
  EXPECT_TRUE(contains(error_of(bad), "empty"));
  EXPECT_TRUE(contains(error_of(dir.path / "none.csv"), "no such file"));
}

TEST(ForceLog, Ft300RecordingBadLines) {
  TempDir dir("ft300");
  const auto path = dir.path / "rec.csv";
  spit(path,
       "x,y,z,Mx,My,Mz\r\n0.1,0.2,0.3,0.01,0.02,0.03\r\n0.1,0.2,0.3\r\n0.1,0.2,0.3,0.01,0.02,0."
       "03\r\n");
  std::string e = error_of(path);
  EXPECT_TRUE(contains(e, path.string() + ":3: 3 columns, expected 6")) << e;

  spit(path, "x,y,z,Mx,My,Mz\r\n0.1,0.2,0.3,0.01,0.02,abc\r\n");
  e = error_of(path);
  EXPECT_TRUE(contains(e, ":2: column 6 (Mz): 'abc'")) << e;

  spit(path,
       "x,y,z,Mx,My,Mz\r\n0.1,0.2,0.3,0.01,0.02,0.03\r\n0.4,0.5,0.6,0.04,0.05,0.06\r\n0.7,0.8,0.");
  const ForceLog log = robot::read_force_log(path);
  ASSERT_EQ(log.samples.size(), 2u);
  EXPECT_EQ(log.samples[1].wrench_sensor, (Wrench{0.4, 0.5, 0.6, 0.04, 0.05, 0.06}));
  EXPECT_EQ(log.samples[1].source_time_s, 0.01);
  ASSERT_EQ(log.warnings.size(), 2u);  // the assumed rate and the partial line
  EXPECT_TRUE(contains(log.warnings[1], ":4: partial last line dropped")) << log.warnings[1];
}

// --- import: the lab's real FT 300 recordings --------------------------------------------------

TEST(ForceLog, ImportsTheLabsRealFt300Recordings) {
  const std::filesystem::path dir =
      std::filesystem::path(DRAWERBENCH_SOURCE_DIR) / ".." / "shared" / "data" / "real-ft300-logs";
  if (!std::filesystem::is_directory(dir)) {
    GTEST_SKIP() << dir << " is not here (a CI clone without ../shared)";
  }
  const std::vector<std::string> names = {"successful_0",   "unsuccessful_0", "unsuccessful_1",
                                          "unsuccessful_2", "unsuccessful_3", "unsuccessful_4",
                                          "unsuccessful_5", "unsuccessful_6"};
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    const auto path = dir / (name + ".csv");
    const std::string text = slurp(path);
    const auto rows = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) - 1;
    const ForceLog log = robot::read_force_log(path);
    EXPECT_EQ(log.format, ForceLogFormat::kFt300Recording);
    EXPECT_EQ(log.version, 0);
    EXPECT_EQ(log.nominal_rate_hz, 100.0);
    EXPECT_TRUE(log.rate_assumed);
    EXPECT_TRUE(log.columns.wrench_sensor);
    EXPECT_FALSE(log.columns.host_time || log.columns.source_time || log.columns.phase ||
                 log.columns.wrench_task || log.columns.tcp_pose);
    ASSERT_EQ(log.warnings.size(), 1u);
    EXPECT_TRUE(contains(log.warnings[0], "100 Hz")) << log.warnings[0];
    ASSERT_EQ(log.samples.size(), rows);
    ASSERT_GT(rows, 3000u);
    EXPECT_DOUBLE_EQ(log.samples.back().source_time_s, static_cast<double>(rows - 1) / 100.0);
    double peak = 0.0;
    for (const auto& s : log.samples) {
      peak = std::max(peak, std::hypot(s.wrench_sensor[0], s.wrench_sensor[1], s.wrench_sensor[2]));
      EXPECT_FALSE(s.wrench_task);
    }
    // The README: peaks of 15-80 N; an FT 300 reads at most 300 N.
    EXPECT_GT(peak, 5.0);
    EXPECT_LT(peak, 300.0);
  }
  const ForceLog first = robot::read_force_log(dir / "successful_0.csv");
  EXPECT_EQ(first.samples[0].wrench_sensor,
            (Wrench{-0.496107, 2.77567, 3.597977, 0.129794, 0.073098, -0.097744}));
}
