#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/robot/tcp_connection.hpp"

namespace drawerbench::robot {

// The dashboard server answered, but not with what the command needs. Connection faults
// (refused, timed out, closed) are ConnectionError instead; these are the controller's refusals
// and replies a client cannot use. The message names the command, the reply, what was expected
// and, where one exists, what the operator should do.
class DashboardError : public std::runtime_error {
 public:
  enum class Kind {
    kNotDashboard,     // the greeting is not the dashboard server's: wrong port or device
    kLocalControl,     // e-Series in Local Control: the pendant must be switched to Remote Control
    kUnlockTooEarly,   // protective stop unlock refused: less than 5 s since the stop
    kCommandFailed,    // "Failed to execute: play", "File not found: <f>", ...
    kUnexpectedReply,  // a reply that is none of the command's known answers
    kWrongState,       // a sequence cannot continue from the robot's current mode
    kTimeout,          // a sequence (bring_up, recovery) did not finish within its timeout
  };
  DashboardError(Kind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

struct DashboardOptions {
  Millis connect_timeout{3000};
  // For each command: sending it and receiving its one-line reply. Loading a large .urp on a
  // real controller takes about a second, hence the margin.
  Millis reply_timeout{5000};
  // How often bring_up and recover_protective_stop poll the controller.
  Millis poll_interval{100};
};

// A client of the UR dashboard server (port 29999): one ASCII command line, one reply line.
// The constructor connects and checks the greeting. Every reply is checked against the answers
// the controller gives for that command; anything else throws DashboardError naming the command,
// the reply and what was expected. No call waits longer than its timeout: a reply timeout (or
// any connection fault) closes the connection, since a late reply would otherwise be read as the
// answer to the next command; make a new client to reconnect.
//
// Calls are serialised by a mutex, so several threads may share one client.
class DashboardClient {
 public:
  static constexpr std::uint16_t kDefaultPort = 29999;

  enum class RobotMode : int {
    kNoController = -1,
    kDisconnected = 0,
    kConfirmSafety = 1,
    kBooting = 2,
    kPowerOff = 3,
    kPowerOn = 4,
    kIdle = 5,
    kBackdrive = 6,
    kRunning = 7
  };
  enum class SafetyMode : int {
    kNormal = 1,
    kReduced = 2,
    kProtectiveStop = 3,
    kRecovery = 4,
    kSafeguardStop = 5,
    kSystemEmergencyStop = 6,
    kRobotEmergencyStop = 7,
    kViolation = 8,
    kFault = 9
  };
  struct ProgramState {
    enum class State { kStopped, kPlaying, kPaused };
    State state = State::kStopped;
    std::string program;  // what the controller names: the running program or the loaded file
  };

  // Connects to host:port and reads the greeting. Throws ConnectionError (refused, timeout: the
  // message tells whether the greeting was missing) or DashboardError kNotDashboard.
  explicit DashboardClient(const std::string& host, std::uint16_t port = kDefaultPort,
                           DashboardOptions options = {});
  ~DashboardClient();
  DashboardClient(const DashboardClient&) = delete;
  DashboardClient& operator=(const DashboardClient&) = delete;

  void power_on();       // "Powering on" (the robot then goes through POWER_ON to IDLE)
  void power_off();      // "Powering off"
  void brake_release();  // "Brake releasing" (IDLE -> RUNNING)
  void play();           // "Starting program"; "Failed to execute: play" -> kCommandFailed
  void stop();           // "Stopped"
  void pause();          // "Pausing program"
  // Loads a program file on the controller ("/programs/x.urp" or relative to its program
  // folder). "File not found: <f>" -> kCommandFailed naming the file.
  void load(const std::string& program_file);
  // "Protective stop releasing"; refused within 5 s of the stop -> kUnlockTooEarly.
  void unlock_protective_stop();
  void close_safety_popup();  // "closing safety popup"

  RobotMode robotmode();
  SafetyMode safetymode();
  ProgramState program_state();
  std::string polyscope_version();  // the whole reply, "URSoftware 5.11.1.108318 (Jun 01 2021)"
  // e-Series: whether the pendant is in Remote Control. CB3 controllers (and e-Series software
  // before Remote Control existed) do not know the command and accept every dashboard command,
  // so for them this is true.
  bool is_in_remote_control();
  bool running();  // "Program running: true|false"
  // The loaded program's path, nullopt when none is loaded.
  std::optional<std::string> get_loaded_program();
  // Ends the session ("Disconnected") and closes the connection; later calls throw kClosed.
  void quit();

  // Sends one command line and returns its reply line, checking only for the Local Control
  // refusal. For commands this class does not wrap.
  std::string request(const std::string& command);

  // From any mode up to RUNNING: power on, wait for IDLE, release the brakes, wait for RUNNING,
  // polling robotmode. Returns at once when already RUNNING. Throws DashboardError kWrongState
  // for modes the dashboard cannot leave (NO_CONTROLLER, DISCONNECTED, CONFIRM_SAFETY: confirm
  // the safety configuration on the pendant; BACKDRIVE) and kTimeout naming the last mode seen.
  // The sequence checks its deadline between commands, so it ends within `timeout` plus one
  // reply timeout.
  void bring_up(Millis timeout);

  // Clears a protective stop: waits until the controller allows the unlock (it refuses during
  // the first 5 s; the unlock is retried until `timeout`), unlocks, closes the safety popup and
  // waits for safety mode NORMAL (or REDUCED, which is normal operation inside a reduced zone).
  // Returns false when there was no protective stop, true when one was cleared. Other stops
  // (emergency stops, safeguard stop, faults, violations) are not the dashboard's to clear:
  // kWrongState. The program that was running is not resumed: the caller sends it again, as
  // on a real robot after a protective stop (and should first find out why it happened).
  bool recover_protective_stop(Millis timeout);

  const std::string& endpoint() const;

 private:
  std::string request_locked(const std::string& command);
  void expect(const std::string& command, const std::string& expected);

  DashboardOptions options_;
  std::unique_ptr<TcpConnection> connection_;
  std::mutex mutex_;  // one command and its reply at a time
};

const char* to_string(DashboardClient::RobotMode mode);
const char* to_string(DashboardClient::SafetyMode mode);
const char* to_string(DashboardClient::ProgramState::State state);

}  // namespace drawerbench::robot
