#pragma once

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/geometry/frames.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/robot/force_source.hpp"

namespace drawerbench::robot {

// Frames of a force measurement, as tags for geometry::FrameTransform (see frames.hpp):
// S, the FT sensor's own frame (its measuring origin and axes, what the FT 300 reports), and
// K, the task frame in which forces are judged (force mode's task frame, a drawer's frame).
struct SensorFrame {};
struct TaskFrame {};
using T_T_S = geometry::FrameTransform<geometry::frame::Tcp, SensorFrame>;  // sensor mount
using T_B_K = geometry::FrameTransform<geometry::frame::Base, TaskFrame>;   // task frame

// Fx, Fy, Fz in N; Mx, My, Mz in N m (the moments about the frame's origin).
using Wrench = std::array<double, 6>;

// A wrench measured in the sensor frame, expressed in the task frame, with the TCP at
// `tcp_pose` (^B T_T), the sensor mounted at `sensor_mount` (^T T_S) and the task frame at
// `task_frame` (^B T_K). With R = ^K R_S and r the position of the sensor's origin relative to
// the task frame's origin, in sensor coordinates: f_K = R f_S and m_K = R (m_S + r x f_S): the
// moment about K's origin adds the lever of the force applied at the sensor.
Wrench wrench_in_task_frame(const Wrench& wrench_S, const geometry::T_B_T& tcp_pose,
                            const T_T_S& sensor_mount, const T_B_K& task_frame);

inline constexpr int kForceLogVersion = 1;

// One row of a force log.
struct ForceLogSample {
  double host_time_s = 0.0;                  // host clock, s since the Unix epoch
  double source_time_s = 0.0;                // the source's own clock (see ForceSample)
  std::string phase;                         // workflow phase ("approach", "grasp", "open", ...)
  Wrench wrench_sensor{};                    // sensor frame S
  std::optional<Wrench> wrench_task;         // task frame K; none when no task frame is set
  std::optional<geometry::UrPose> tcp_pose;  // ^B T_T; none when the pose is not known
  friend bool operator==(const ForceLogSample&, const ForceLogSample&) = default;
};

struct ForceLogWriterOptions {
  // What the forces come from, written into the header (ForceSource::name()). Required.
  std::string source;
  // Replace an existing file; by default opening an existing file fails, so that a finished
  // experiment's log is never lost to a repeated command.
  bool overwrite = false;
  // The source's sample rate, for readers (0 = unknown).
  double nominal_rate_hz = 0.0;
  // ^T T_S, and the task frame ^B T_K; without a task frame the task-frame columns stay empty.
  T_T_S sensor_mount;
  std::optional<T_B_K> task_frame;
  // Buffered rows reach the file at least this often (at most 1 s: a crash then loses at most
  // the last second of samples).
  std::chrono::milliseconds flush_interval{250};
};

// Writes a force log (CSV, docs/formats.md "Force log") sample by sample. The header is on disk
// when the constructor returns; rows are buffered and flushed by a background thread every
// flush_interval, before the first row of a new phase, and on close, so a killed process leaves
// a well-formed file that lacks at most the last flush_interval of samples (plus a partial last
// line, which read_force_log drops). Thread-safe; write() never waits for the disk beyond the
// buffered write and the occasional flush.
class ForceLogWriter {
 public:
  // Throws InputError naming the path when the file exists (without overwrite), its directory
  // does not exist or it cannot be created; std::invalid_argument for an empty source or a
  // flush interval outside (0, 1 s].
  ForceLogWriter(std::filesystem::path path, ForceLogWriterOptions options);
  ~ForceLogWriter();  // close(); errors are lost here, call close() to see them
  ForceLogWriter(const ForceLogWriter&) = delete;
  ForceLogWriter& operator=(const ForceLogWriter&) = delete;

  // Appends one row. Throws std::invalid_argument for non-finite numbers or a phase with a line
  // end, std::runtime_error naming the file when writing failed (now or in the last flush) or
  // the log is closed.
  void write(const ForceLogSample& sample);
  // A source's sample in the current phase; the task-frame wrench is computed from the options'
  // mount and task frame when a TCP pose is given.
  void write(const ForceSample& sample, const std::optional<geometry::UrPose>& tcp_pose);
  // The phase for write(ForceSample, ...); rows written so far are flushed.
  void set_phase(std::string phase);

  void flush();
  // Flushes, fsyncs and closes; idempotent. Throws like write() on a failed write.
  void close();

  std::uint64_t samples_written() const;
  const std::filesystem::path& path() const { return path_; }

 private:
  void write_row_locked(const ForceLogSample& sample);
  void flush_locked();
  void check_error_locked() const;
  void flusher();

  std::filesystem::path path_;
  ForceLogWriterOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::unique_ptr<char[]> buffer_;  // stdio's buffer; outlives file_
  std::FILE* file_ = nullptr;
  bool dirty_ = false;
  bool closing_ = false;
  std::string error_;  // the first write or flush failure
  std::string phase_;
  std::optional<std::string> last_row_phase_;
  std::uint64_t written_ = 0;
  std::string line_;  // reused row buffer
  std::thread flush_thread_;
};

enum class ForceLogFormat {
  kDrawerBench,     // written by ForceLogWriter
  kFt300Recording,  // the lab's FT 300 recordings: header x,y,z,Mx,My,Mz, no time column
};

// Which columns the file had. The FT 300 recordings have the sensor wrench only.
struct ForceLogColumns {
  bool host_time = false;
  bool source_time = false;
  bool phase = false;
  bool wrench_sensor = false;
  bool wrench_task = false;
  bool tcp_pose = false;
};

struct ForceLog {
  std::filesystem::path path;
  ForceLogFormat format = ForceLogFormat::kDrawerBench;
  int version = 0;               // kForceLogVersion for our logs, 0 for recordings without one
  std::string source;            // the header's source, or a description of the recording
  std::string start_time;        // ISO 8601 UTC from the header; empty when unknown
  double nominal_rate_hz = 0.0;  // 0 = unknown
  // True when the rate is not from the file (FT 300 recordings: 100 Hz, the stream's rate;
  // source_time_s is then row index / rate and host_time_s is 0).
  bool rate_assumed = false;
  ForceLogColumns columns;
  std::optional<T_T_S> sensor_mount;  // from our header
  std::optional<T_B_K> task_frame;    // from our header; none when the log had none
  std::vector<ForceLogSample> samples;
  // Not errors: a dropped partial last line (a crashed writer), the assumed rate.
  std::vector<std::string> warnings;
};

// Reads a DrawerBench force log or an FT 300 recording (told apart by the first line). Throws
// InputError naming the file, the line and the column, what is wrong and the fix, for a missing
// or unknown file, a wrong version or header, and a malformed line; a partial last line is
// dropped with a warning instead.
ForceLog read_force_log(const std::filesystem::path& path);

// The CSV header row of format version 1.
const std::vector<std::string>& force_log_columns();

}  // namespace drawerbench::robot
