#include "core/robot/force_log.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "core/common/input_error.hpp"

namespace drawerbench::robot {

namespace {

constexpr std::string_view kFormatLine = "# format: drawerbench-force-log";
constexpr std::string_view kFt300Header = "x,y,z,Mx,My,Mz";
constexpr std::array<std::string_view, 6> kFt300Columns = {"x", "y", "z", "Mx", "My", "Mz"};
// The URCap streams at about 100 Hz and the recordings keep one row per streamed tuple.
constexpr double kFt300RateHz = 100.0;
constexpr std::size_t kTaskColumn = 9;   // first Fx_K
constexpr std::size_t kPoseColumn = 15;  // first tcp_x
constexpr std::size_t kBufferBytes = 1 << 16;

Eigen::Vector3d head(const Wrench& w) { return {w[0], w[1], w[2]}; }
Eigen::Vector3d tail(const Wrench& w) { return {w[3], w[4], w[5]}; }

std::string iso_utc(std::chrono::system_clock::time_point t) {
  const auto us =
      std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(us / 1000000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[40];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &tm);
  char fraction[16];
  std::snprintf(fraction, sizeof fraction, ".%06lldZ", static_cast<long long>(us % 1000000));
  return std::string(text) + fraction;
}

// RFC 4180 quoting where a reader would otherwise split or trim the text.
std::string csv_field(const std::string& text) {
  const bool needs_quotes =
      text.find_first_of(",\"") != std::string::npos ||
      (!text.empty() && (std::isspace(static_cast<unsigned char>(text.front())) ||
                         std::isspace(static_cast<unsigned char>(text.back()))));
  if (!needs_quotes) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void append_number(std::string& line, double value, const std::string& column) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument("force log: column " + column + " is not finite (" +
                                std::to_string(value) + ")");
  }
  line += geometry::format_number(value);
}

std::string pose_text(const Eigen::Isometry3d& t) {
  return geometry::to_string(geometry::to_ur_pose(t));
}

// --- reading -------------------------------------------------------------------------------

struct Line {
  std::string_view text;  // without the line end
  std::size_t number = 0;
  bool terminated = false;  // ended in '\n'
};

std::vector<Line> split_lines(std::string_view content) {
  std::vector<Line> lines;
  std::size_t start = 0;
  std::size_t number = 1;
  while (start < content.size()) {
    const std::size_t end = content.find('\n', start);
    Line line;
    line.number = number++;
    line.terminated = end != std::string_view::npos;
    line.text = content.substr(start, (line.terminated ? end : content.size()) - start);
    if (!line.text.empty() && line.text.back() == '\r') line.text.remove_suffix(1);
    lines.push_back(line);
    if (!line.terminated) break;
    start = end + 1;
  }
  return lines;
}

[[noreturn]] void fail(const std::filesystem::path& path, std::size_t line,
                       const std::string& problem, const std::string& fix) {
  throw InputError(path.string() + (line ? ":" + std::to_string(line) : std::string()), "", problem,
                   fix);
}

// Splits one CSV line; nullopt (with the 1-based column in `bad_column`) on a broken quote.
std::optional<std::vector<std::string>> split_csv(std::string_view line, std::size_t& bad_column) {
  std::vector<std::string> fields;
  std::size_t i = 0;
  for (;;) {
    std::string field;
    if (i < line.size() && line[i] == '"') {
      ++i;
      for (;;) {
        if (i >= line.size()) {
          bad_column = fields.size() + 1;
          return std::nullopt;
        }
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field += line[i++];
      }
      if (i < line.size() && line[i] != ',') {
        bad_column = fields.size() + 1;
        return std::nullopt;
      }
    } else {
      const std::size_t end = std::min(line.find(',', i), line.size());
      field.assign(line.substr(i, end - i));
      i = end;
    }
    fields.push_back(std::move(field));
    if (i >= line.size()) return fields;
    ++i;  // the comma
  }
}

std::optional<double> parse_number(std::string_view text) {
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::string trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  return std::string(s);
}

// "p[x, y, z, rx, ry, rz]" as written by geometry::to_string.
std::optional<geometry::UrPose> parse_pose(std::string_view text) {
  if (text.size() < 3 || text.substr(0, 2) != "p[" || text.back() != ']') return std::nullopt;
  text = text.substr(2, text.size() - 3);
  std::array<double, 6> v{};
  for (std::size_t k = 0; k < 6; ++k) {
    const std::size_t comma = std::min(text.find(','), text.size());
    if ((k < 5) == (comma == text.size())) return std::nullopt;
    const auto value = parse_number(trim(text.substr(0, comma)));
    if (!value) return std::nullopt;
    v[k] = *value;
    text = text.substr(std::min(comma + 1, text.size()));
  }
  return geometry::UrPose::from_array(v);
}

// Reads a whole file; the logs are at most some tens of megabytes.
std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    fail(path, 0,
         std::filesystem::exists(path)
             ? "cannot be opened (" + std::string(std::strerror(errno)) + ")"
             : "no such file",
         "check the path");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Parses the six numbers of a wrench or pose group starting at `first`; nullopt when all six
// cells are empty (not recorded). `required` groups must be present.
std::optional<std::array<double, 6>> parse_group(const std::vector<std::string>& fields,
                                                 std::size_t first, bool required,
                                                 const std::filesystem::path& path,
                                                 std::size_t line) {
  const auto& names = force_log_columns();
  std::size_t empty = 0;
  for (std::size_t k = 0; k < 6; ++k) empty += fields[first + k].empty() ? 1 : 0;
  if (empty == 6 && !required) return std::nullopt;
  std::array<double, 6> v{};
  for (std::size_t k = 0; k < 6; ++k) {
    const std::string& cell = fields[first + k];
    const auto value = parse_number(cell);
    if (!value) {
      fail(path, line,
           "column " + std::to_string(first + k + 1) + " (" + names[first + k] + "): '" + cell +
               "' is not a finite number",
           empty > 0 && empty < 6
               ? "a group of six columns is either all numbers or all empty (not recorded)"
               : "write plain decimal numbers, or regenerate the log");
    }
    v[k] = *value;
  }
  return v;
}

ForceLog read_drawerbench(const std::filesystem::path& path, const std::vector<Line>& lines) {
  ForceLog log;
  log.path = path;
  log.format = ForceLogFormat::kDrawerBench;
  std::map<std::string, std::pair<std::string, std::size_t>> keys;  // key -> value, line
  std::size_t i = 1;
  for (; i < lines.size() && lines[i].text.starts_with('#'); ++i) {
    const std::string_view body = lines[i].text.substr(1);
    const std::size_t colon = body.find(':');
    if (colon == std::string_view::npos) continue;  // free-text comment
    keys[trim(body.substr(0, colon))] = {trim(body.substr(colon + 1)), lines[i].number};
  }
  const auto version = keys.find("version");
  if (version == keys.end()) {
    fail(path, 0, "no '# version: N' line in the header",
         "the header was damaged; restore it from another log of the same version");
  }
  const auto v = parse_number(version->second.first);
  if (!v || *v != std::floor(*v) || *v < 1) {
    fail(path, version->second.second,
         "version '" + version->second.first + "' is not a format version",
         "the header was damaged; it should read '# version: " + std::to_string(kForceLogVersion) +
             "'");
  }
  log.version = static_cast<int>(*v);
  if (log.version > kForceLogVersion) {
    fail(path, version->second.second,
         "force log format version " + std::to_string(log.version) +
             " is newer than this reader's (" + std::to_string(kForceLogVersion) + ")",
         "read it with the DrawerBench version that wrote it, or update DrawerBench");
  }
  auto value_of = [&](const std::string& key) -> const std::pair<std::string, std::size_t>* {
    const auto it = keys.find(key);
    return it == keys.end() ? nullptr : &it->second;
  };
  if (const auto* s = value_of("source")) log.source = s->first;
  if (const auto* s = value_of("start_time")) log.start_time = s->first;
  if (const auto* s = value_of("nominal_rate_hz")) {
    const auto rate = parse_number(s->first);
    if (!rate || *rate < 0) {
      fail(path, s->second, "nominal_rate_hz '" + s->first + "' is not a rate in Hz",
           "write a number >= 0 (0 = unknown)");
    }
    log.nominal_rate_hz = *rate;
  }
  if (const auto* s = value_of("sensor_mount_T_T_S")) {
    const auto pose = parse_pose(s->first);
    if (!pose) {
      fail(path, s->second, "sensor_mount_T_T_S '" + s->first + "' is not a UR pose",
           "write it as p[x, y, z, rx, ry, rz]");
    }
    log.sensor_mount = T_T_S(geometry::to_isometry(*pose));
  }
  if (const auto* s = value_of("task_frame_T_B_K"); s && s->first != "none") {
    const auto pose = parse_pose(s->first);
    if (!pose) {
      fail(path, s->second, "task_frame_T_B_K '" + s->first + "' is not a UR pose",
           "write it as p[x, y, z, rx, ry, rz], or none");
    }
    log.task_frame = T_B_K(geometry::to_isometry(*pose));
  }

  const auto& names = force_log_columns();
  if (i >= lines.size()) {
    fail(path, 0, "the header ends without the column row",
         "the file was cut inside its header; there are no samples to read");
  }
  {
    const Line& header = lines[i];
    std::string expected;
    for (const auto& c : names) expected += (expected.empty() ? "" : ",") + c;
    std::size_t bad = 0;
    const auto fields = split_csv(header.text, bad);
    const std::size_t n = fields ? fields->size() : 0;
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (k >= n || (*fields)[k] != names[k]) {
        fail(path, header.number,
             "column " + std::to_string(k + 1) + " of the header row is '" +
                 (k < n ? (*fields)[k] : std::string()) + "', expected '" + names[k] + "'",
             "the column row of format version 1 is " + expected);
      }
    }
    if (n != names.size()) {
      fail(path, header.number,
           "the header row has " + std::to_string(n) + " columns, expected " +
               std::to_string(names.size()),
           "the column row of format version 1 is " + expected);
    }
    ++i;
  }
  log.columns = {true, true, true, true, true, true};

  for (; i < lines.size(); ++i) {
    const Line& line = lines[i];
    if (line.text.empty()) {
      bool rest_empty = true;
      for (std::size_t k = i; k < lines.size(); ++k)
        rest_empty = rest_empty && lines[k].text.empty();
      if (rest_empty) break;
      fail(path, line.number, "empty line between samples", "remove the empty line");
    }
    if (!line.terminated) {
      // The writer ends every row with '\n': a row without one was cut by a crash, and even if
      // it parses, its last number may have lost digits.
      log.warnings.push_back(path.string() + ":" + std::to_string(line.number) +
                             ": partial last line dropped (the writer stopped while writing it)");
      break;
    }
    std::size_t bad = 0;
    const auto fields = split_csv(line.text, bad);
    if (!fields) {
      fail(path, line.number, "column " + std::to_string(bad) + ": unterminated or misplaced quote",
           "quote text as \"...\" and double quotes inside it");
    }
    if (fields->size() != names.size()) {
      fail(path, line.number,
           std::to_string(fields->size()) + " columns, expected " + std::to_string(names.size()),
           "every row has the header's columns; empty cells mean not recorded");
    }
    ForceLogSample s;
    for (std::size_t k = 0; k < 2; ++k) {
      const auto t = parse_number((*fields)[k]);
      if (!t) {
        fail(path, line.number,
             "column " + std::to_string(k + 1) + " (" + names[k] + "): '" + (*fields)[k] +
                 "' is not a finite number",
             "times are seconds as plain decimal numbers");
      }
      (k == 0 ? s.host_time_s : s.source_time_s) = *t;
    }
    s.phase = (*fields)[2];
    s.wrench_sensor = *parse_group(*fields, 3, true, path, line.number);
    s.wrench_task = parse_group(*fields, kTaskColumn, false, path, line.number);
    if (const auto pose = parse_group(*fields, kPoseColumn, false, path, line.number)) {
      s.tcp_pose = geometry::UrPose::from_array(*pose);
    }
    log.samples.push_back(std::move(s));
  }
  return log;
}

ForceLog read_ft300(const std::filesystem::path& path, const std::vector<Line>& lines) {
  ForceLog log;
  log.path = path;
  log.format = ForceLogFormat::kFt300Recording;
  log.source =
      "Robotiq FT 300 recording (URCap stream; columns x,y,z,Mx,My,Mz = Fx,Fy,Fz in N, "
      "Mx,My,Mz in N m, sensor frame; no time column)";
  log.nominal_rate_hz = kFt300RateHz;
  log.rate_assumed = true;
  log.columns.wrench_sensor = true;
  log.warnings.push_back(path.string() +
                         ": no time column; samples assumed 10 ms apart (the FT 300 stream's "
                         "nominal 100 Hz): source_time_s = row index / 100, host_time_s = 0");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const Line& line = lines[i];
    if (line.text.empty()) {
      bool rest_empty = true;
      for (std::size_t k = i; k < lines.size(); ++k)
        rest_empty = rest_empty && lines[k].text.empty();
      if (rest_empty) break;
      fail(path, line.number, "empty line between samples", "remove the empty line");
    }
    std::size_t bad = 0;
    const auto fields = split_csv(line.text, bad);
    std::optional<Wrench> w;
    std::string problem;
    if (!fields || fields->size() != 6) {
      problem = (fields ? std::to_string(fields->size()) : std::string("unreadable")) +
                " columns, expected 6 (x,y,z,Mx,My,Mz)";
    } else {
      w = Wrench{};
      for (std::size_t k = 0; k < 6 && w; ++k) {
        const auto value = parse_number((*fields)[k]);
        if (!value) {
          problem = "column " + std::to_string(k + 1) + " (" + std::string(kFt300Columns[k]) +
                    "): '" + (*fields)[k] + "' is not a finite number";
          w.reset();
        } else {
          (*w)[k] = *value;
        }
      }
    }
    if (!w) {
      // Other tools may omit the final line end, so a last line that parses is kept; one that
      // does not is what a crash leaves.
      if (!line.terminated) {
        log.warnings.push_back(path.string() + ":" + std::to_string(line.number) +
                               ": partial last line dropped (" + problem + ")");
        break;
      }
      fail(path, line.number, problem, "fix or remove this line");
    }
    ForceLogSample s;
    s.source_time_s = static_cast<double>(log.samples.size()) / kFt300RateHz;
    s.wrench_sensor = *w;
    log.samples.push_back(std::move(s));
  }
  return log;
}

}  // namespace

Wrench wrench_in_task_frame(const Wrench& wrench_S, const geometry::T_B_T& tcp_pose,
                            const T_T_S& sensor_mount, const T_B_K& task_frame) {
  const geometry::FrameTransform<TaskFrame, SensorFrame> T_K_S =
      task_frame.inverse() * tcp_pose * sensor_mount;
  const Eigen::Matrix3d R = T_K_S.rotation();
  // T_K_S's translation is the sensor's origin in K; R^T brings it into sensor coordinates.
  const Eigen::Vector3d r = R.transpose() * T_K_S.translation();
  const Eigen::Vector3d f = head(wrench_S);
  const Eigen::Vector3d m = tail(wrench_S);
  const Eigen::Vector3d f_K = R * f;
  const Eigen::Vector3d m_K = R * (m + r.cross(f));
  return {f_K.x(), f_K.y(), f_K.z(), m_K.x(), m_K.y(), m_K.z()};
}

const std::vector<std::string>& force_log_columns() {
  static const std::vector<std::string> columns = {
      "host_time_s", "source_time_s", "phase", "Fx_S",  "Fy_S",   "Fz_S",   "Mx_S",
      "My_S",        "Mz_S",          "Fx_K",  "Fy_K",  "Fz_K",   "Mx_K",   "My_K",
      "Mz_K",        "tcp_x",         "tcp_y", "tcp_z", "tcp_rx", "tcp_ry", "tcp_rz"};
  return columns;
}

ForceLogWriter::ForceLogWriter(std::filesystem::path path, ForceLogWriterOptions options)
    : path_(std::move(path)), options_(std::move(options)) {
  if (options_.source.empty()) {
    throw std::invalid_argument(
        "ForceLogWriter: the source name is empty; name what the forces "
        "come from");
  }
  if (options_.source.find_first_of("\r\n") != std::string::npos) {
    throw std::invalid_argument(
        "ForceLogWriter: the source name contains a line end, which "
        "would end its header line");
  }
  if (options_.flush_interval <= std::chrono::milliseconds(0) ||
      options_.flush_interval > std::chrono::seconds(1)) {
    throw std::invalid_argument("ForceLogWriter: flush_interval must be in (0, 1 s], got " +
                                std::to_string(options_.flush_interval.count()) + " ms");
  }
  const std::filesystem::path dir = path_.parent_path();
  std::error_code ec;
  if (!dir.empty() && !std::filesystem::is_directory(dir, ec)) {
    throw InputError(path_.string(), "", "the directory '" + dir.string() + "' does not exist",
                     "create it first, or choose another path");
  }
  // "x": exclusive creation, so an existing log is never truncated, not even by a race.
  file_ = std::fopen(path_.c_str(), options_.overwrite ? "w" : "wx");
  if (!file_) {
    const int err = errno;
    if (err == EEXIST) {
      throw InputError(path_.string(), "", "the file already exists",
                       "choose another name, move the old log away, or pass the overwrite "
                       "option");
    }
    throw InputError(path_.string(), "", std::string("cannot be created: ") + std::strerror(err),
                     "check the path and the directory's permissions");
  }
  // Our own buffer: glibc ignores the size when setvbuf gets none. Rows reach the disk through
  // the timed flushes rather than whenever a small buffer fills: a few writes a second.
  buffer_ = std::make_unique<char[]>(kBufferBytes);
  static_cast<void>(std::setvbuf(file_, buffer_.get(), _IOFBF, kBufferBytes));

  const auto now = std::chrono::system_clock::now();
  std::ostringstream h;
  h << kFormatLine << "\n"
    << "# version: " << kForceLogVersion << "\n"
    << "# source: " << options_.source << "\n"
    << "# start_time: " << iso_utc(now) << "\n"
    << "# start_host_time_s: "
    << geometry::format_number(std::chrono::duration<double>(now.time_since_epoch()).count())
    << "\n"
    << "# nominal_rate_hz: " << geometry::format_number(options_.nominal_rate_hz) << "\n"
    << "# units: times s; forces N; moments N m; positions m; rotations rad (axis-angle "
       "rotation vector, as UR poses)\n"
    << "# frame S: the force/torque sensor's own frame (its measuring origin and axes, as the "
       "sensor reports); mounted at sensor_mount_T_T_S in the TCP frame\n"
    << "# frame K: the task frame, given in the base frame by task_frame_T_B_K; *_K moments are "
       "about K's origin\n"
    << "# frame B: the robot base frame as the controller reports actual_TCP_pose; tcp_* is the "
       "TCP pose in B\n"
    << "# sensor_mount_T_T_S: " << pose_text(options_.sensor_mount.isometry()) << "\n"
    << "# task_frame_T_B_K: "
    << (options_.task_frame ? pose_text(options_.task_frame->isometry()) : std::string("none"))
    << "\n"
    << "# cells: host_time_s = host clock, s since the Unix epoch; source_time_s = the "
       "source's clock; empty cells = not recorded\n";
  for (std::size_t k = 0; k < force_log_columns().size(); ++k) {
    h << (k ? "," : "") << force_log_columns()[k];
  }
  h << "\n";
  const std::string header = h.str();
  // The header goes to disk at once: a log that is cut later still says what it holds.
  if (std::fwrite(header.data(), 1, header.size(), file_) != header.size() ||
      std::fflush(file_) != 0) {
    const int err = errno;
    std::fclose(file_);
    file_ = nullptr;
    throw InputError(path_.string(), "", std::string("cannot be written: ") + std::strerror(err),
                     "check the free disk space");
  }
  flush_thread_ = std::thread(&ForceLogWriter::flusher, this);
}

ForceLogWriter::~ForceLogWriter() {
  try {
    close();
  } catch (const std::exception&) {
    // A destructor cannot report; close() explicitly to see the error.
  }
}

void ForceLogWriter::check_error_locked() const {
  if (!error_.empty()) {
    throw std::runtime_error("force log " + path_.string() + ": " + error_);
  }
  if (!file_) throw std::runtime_error("force log " + path_.string() + " is closed");
}

void ForceLogWriter::write(const ForceLogSample& sample) {
  std::lock_guard lock(mutex_);
  check_error_locked();
  write_row_locked(sample);
}

void ForceLogWriter::write(const ForceSample& sample,
                           const std::optional<geometry::UrPose>& tcp_pose) {
  std::lock_guard lock(mutex_);
  check_error_locked();
  ForceLogSample row;
  row.host_time_s = sample.host_time_s;
  row.source_time_s = sample.source_time_s;
  row.phase = phase_;
  row.wrench_sensor = sample.wrench;
  row.tcp_pose = tcp_pose;
  if (tcp_pose && options_.task_frame) {
    row.wrench_task =
        wrench_in_task_frame(sample.wrench, geometry::T_B_T(geometry::to_isometry(*tcp_pose)),
                             options_.sensor_mount, *options_.task_frame);
  }
  write_row_locked(row);
}

void ForceLogWriter::write_row_locked(const ForceLogSample& sample) {
  if (sample.phase.find_first_of("\r\n") != std::string::npos) {
    throw std::invalid_argument("force log: the phase name '" + sample.phase +
                                "' contains a line end");
  }
  const auto& names = force_log_columns();
  line_.clear();
  append_number(line_, sample.host_time_s, names[0]);
  line_ += ',';
  append_number(line_, sample.source_time_s, names[1]);
  line_ += ',';
  line_ += csv_field(sample.phase);
  auto group = [&](const std::optional<std::array<double, 6>>& v, std::size_t first) {
    for (std::size_t k = 0; k < 6; ++k) {
      line_ += ',';
      if (v) append_number(line_, (*v)[k], names[first + k]);
    }
  };
  group(sample.wrench_sensor, 3);
  group(sample.wrench_task, kTaskColumn);
  group(sample.tcp_pose ? std::optional(sample.tcp_pose->to_array()) : std::nullopt, kPoseColumn);
  line_ += '\n';
  // The previous phase is complete on disk before the next one starts.
  if (last_row_phase_ && *last_row_phase_ != sample.phase) flush_locked();
  if (std::fwrite(line_.data(), 1, line_.size(), file_) != line_.size()) {
    error_ = std::string("write failed: ") + std::strerror(errno);
    check_error_locked();
  }
  dirty_ = true;
  last_row_phase_ = sample.phase;
  ++written_;
}

void ForceLogWriter::set_phase(std::string phase) {
  if (phase.find_first_of("\r\n") != std::string::npos) {
    throw std::invalid_argument("force log: the phase name '" + phase + "' contains a line end");
  }
  std::lock_guard lock(mutex_);
  phase_ = std::move(phase);
  if (file_) flush_locked();
}

void ForceLogWriter::flush() {
  std::lock_guard lock(mutex_);
  check_error_locked();
  flush_locked();
  check_error_locked();
}

void ForceLogWriter::flush_locked() {
  if (!file_ || !dirty_) return;
  if (std::fflush(file_) != 0 && error_.empty()) {
    error_ = std::string("flush failed: ") + std::strerror(errno);
  }
  dirty_ = false;
}

void ForceLogWriter::flusher() {
  std::unique_lock lock(mutex_);
  while (!closing_) {
    wake_.wait_for(lock, options_.flush_interval, [this] { return closing_; });
    flush_locked();
  }
}

void ForceLogWriter::close() {
  std::thread flusher;
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
    flusher = std::move(flush_thread_);
  }
  wake_.notify_all();
  if (flusher.joinable()) flusher.join();
  std::lock_guard lock(mutex_);
  if (!file_) {
    if (!error_.empty()) check_error_locked();
    return;
  }
  flush_locked();
  // fsync: a closed log survives a power loss too, not only a crash of this process.
  if (::fsync(fileno(file_)) != 0 && error_.empty() && errno != EINVAL) {
    error_ = std::string("fsync failed: ") + std::strerror(errno);
  }
  if (std::fclose(file_) != 0 && error_.empty()) {
    error_ = std::string("close failed: ") + std::strerror(errno);
  }
  file_ = nullptr;
  if (!error_.empty()) throw std::runtime_error("force log " + path_.string() + ": " + error_);
}

std::uint64_t ForceLogWriter::samples_written() const {
  std::lock_guard lock(mutex_);
  return written_;
}

ForceLog read_force_log(const std::filesystem::path& path) {
  const std::string content = read_file(path);
  std::string_view text = content;
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // a UTF-8 byte order mark
  const std::vector<Line> lines = split_lines(text);
  if (lines.empty()) {
    fail(path, 0, "the file is empty",
         "a force log starts with '" + std::string(kFormatLine) + "', an FT 300 recording with '" +
             std::string(kFt300Header) + "'");
  }
  const std::string first = trim(lines[0].text);
  if (first == kFormatLine) return read_drawerbench(path, lines);
  if (first == kFt300Header) return read_ft300(path, lines);
  fail(path, 1,
       "neither a DrawerBench force log nor an FT 300 recording: the first line is '" +
           first.substr(0, 80) + "'",
       "a force log starts with '" + std::string(kFormatLine) +
           "', an FT 300 recording with the header '" + std::string(kFt300Header) + "'");
}

}  // namespace drawerbench::robot
