#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace drawerbench::robot {

// Where a wrench is expressed.
enum class WrenchFrame {
  kSensor,  // the FT 300's own frame (URCap stream, direct serial)
  kBase,    // the robot base frame (RTDE actual_TCP_force: at the TCP, payload-compensated)
};

struct ForceSample {
  // Host receive time, seconds since the Unix epoch (system clock), for logs and plots.
  double host_time_s = 0.0;
  // The source's own time stamp in seconds when it has one (RTDE `timestamp`: controller uptime),
  // otherwise the steady-clock seconds since the source started.
  double source_time_s = 0.0;
  std::array<double, 6> wrench{};  // Fx, Fy, Fz in N; Mx, My, Mz in N m
  // The TCP pose (x, y, z, rx, ry, rz in the base frame) at this sample, when the source knows
  // it (RTDE does; the FT 300 alone does not).
  std::optional<std::array<double, 6>> tcp_pose;
};

struct ForceSourceStats {
  std::uint64_t received = 0;    // samples parsed
  std::uint64_t dropped = 0;     // samples lost because the consumer did not take them in time
  std::uint64_t malformed = 0;   // frames or tuples rejected (bad CRC, bad text, ...)
  std::uint64_t reconnects = 0;  // successful reconnections after a drop
  bool connected = false;
  std::string last_error;  // the latest fault, empty if none
};

// One interface for the three ways DrawerBench reads forces: the Robotiq URCap's ASCII stream
// (port 63351 of the controller), the FT 300's direct serial streaming, and RTDE
// actual_TCP_force. A source runs its own reader thread after start(); take() and wait_next()
// never block the reader. Every fault (connection lost, garbage, silence) is reported in stats()
// and, for the caller waiting on data, as an exception or an empty result with a timeout; no call
// hangs.
class ForceSource {
 public:
  virtual ~ForceSource() = default;
  virtual std::string name() const = 0;  // e.g. "FT 300 URCap stream at 127.0.0.1:63351"
  virtual WrenchFrame frame() const = 0;
  // Connects and starts streaming; throws ConnectionError (tcp_connection.hpp) or
  // std::runtime_error naming the device and the fix.
  virtual void start() = 0;
  // Stops streaming and joins the reader. Idempotent; also done by the destructor.
  virtual void stop() = 0;
  // Everything received since the last call, oldest first; never blocks.
  virtual std::vector<ForceSample> take() = 0;
  // The next sample, waiting at most `timeout`; nullopt on a timeout.
  virtual std::optional<ForceSample> wait_next(std::chrono::milliseconds timeout) = 0;
  virtual ForceSourceStats stats() const = 0;
};

}  // namespace drawerbench::robot
