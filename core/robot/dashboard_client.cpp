#include "core/robot/dashboard_client.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <string_view>
#include <thread>
#include <utility>

namespace drawerbench::robot {

using Clock = std::chrono::steady_clock;
using Kind = DashboardError::Kind;
using RobotMode = DashboardClient::RobotMode;
using SafetyMode = DashboardClient::SafetyMode;

namespace {

constexpr std::string_view kGreeting = "Connected: Universal Robots Dashboard Server";
constexpr std::string_view kLocalControlRefusal =
    "Command is not allowed due to safety reasons, please switch robot to Remote Control mode";
constexpr std::string_view kUnlockRefusal =
    "Cannot unlock protective stop until 5s after occurrence";
constexpr std::string_view kFailedToExecute = "Failed to execute: ";
constexpr std::string_view kNotUnderstood = "could not understand";
// The controller refuses an unlock for 5 s after the stop; retrying faster than this only
// floods it with commands that are bound to be refused.
constexpr Millis kUnlockRetryInterval{500};

constexpr std::array<std::pair<std::string_view, RobotMode>, 9> kRobotModes{{
    {"NO_CONTROLLER", RobotMode::kNoController},
    {"DISCONNECTED", RobotMode::kDisconnected},
    {"CONFIRM_SAFETY", RobotMode::kConfirmSafety},
    {"BOOTING", RobotMode::kBooting},
    {"POWER_OFF", RobotMode::kPowerOff},
    {"POWER_ON", RobotMode::kPowerOn},
    {"IDLE", RobotMode::kIdle},
    {"BACKDRIVE", RobotMode::kBackdrive},
    {"RUNNING", RobotMode::kRunning},
}};

constexpr std::array<std::pair<std::string_view, SafetyMode>, 9> kSafetyModes{{
    {"NORMAL", SafetyMode::kNormal},
    {"REDUCED", SafetyMode::kReduced},
    {"PROTECTIVE_STOP", SafetyMode::kProtectiveStop},
    {"RECOVERY", SafetyMode::kRecovery},
    {"SAFEGUARD_STOP", SafetyMode::kSafeguardStop},
    {"SYSTEM_EMERGENCY_STOP", SafetyMode::kSystemEmergencyStop},
    {"ROBOT_EMERGENCY_STOP", SafetyMode::kRobotEmergencyStop},
    {"VIOLATION", SafetyMode::kViolation},
    {"FAULT", SafetyMode::kFault},
}};

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

std::string trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  return std::string(s);
}

template <class Table>
std::string names_of(const Table& table) {
  std::string out;
  for (const auto& [name, value] : table) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

std::string ms_text(Millis t) { return std::to_string(t.count()) + " ms"; }

Millis left_until(Clock::time_point deadline) {
  return std::max(Millis(0), std::chrono::duration_cast<Millis>(deadline - Clock::now()));
}

// Sleeps for `interval`, but never past the deadline.
void nap(Millis interval, Clock::time_point deadline) {
  std::this_thread::sleep_for(std::min(interval, left_until(deadline)));
}

}  // namespace

const char* to_string(RobotMode mode) {
  for (const auto& [name, value] : kRobotModes) {
    if (value == mode) return name.data();
  }
  return "UNKNOWN";
}

const char* to_string(SafetyMode mode) {
  for (const auto& [name, value] : kSafetyModes) {
    if (value == mode) return name.data();
  }
  return "UNKNOWN";
}

const char* to_string(DashboardClient::ProgramState::State state) {
  switch (state) {
    case DashboardClient::ProgramState::State::kStopped:
      return "STOPPED";
    case DashboardClient::ProgramState::State::kPlaying:
      return "PLAYING";
    case DashboardClient::ProgramState::State::kPaused:
      return "PAUSED";
  }
  return "UNKNOWN";
}

DashboardClient::DashboardClient(const std::string& host, std::uint16_t port,
                                 DashboardOptions options)
    : options_(options) {
  connection_ = TcpConnection::connect(host, port, options_.connect_timeout, "dashboard");
  const std::string& where = connection_->endpoint();
  std::string greeting;
  try {
    // A greeting is short; a peer that sends a kilobyte without a line end is something else.
    greeting = trim(connection_->read_line(options_.reply_timeout, 1024));
  } catch (const ConnectionError& e) {
    connection_->shutdown();
    if (e.kind() == ConnectionError::Kind::kProtocol) {
      throw DashboardError(Kind::kNotDashboard,
                           where +
                               " is not a UR dashboard server: it sends data without line "
                               "ends; check the port (the dashboard server is on 29999)");
    }
    if (e.kind() == ConnectionError::Kind::kTimeout) {
      throw ConnectionError(e.kind(), "dashboard at " + where + ": no greeting within " +
                                          ms_text(options_.reply_timeout) +
                                          "; a dashboard server greets at once, so this port "
                                          "is probably not the dashboard server (29999)");
    }
    throw ConnectionError(e.kind(),
                          "dashboard at " + where + ": waiting for the greeting: " + e.what());
  }
  if (greeting != kGreeting) {
    connection_->shutdown();
    throw DashboardError(Kind::kNotDashboard,
                         where + " is not a UR dashboard server: it greeted with '" + greeting +
                             "' instead of '" + std::string(kGreeting) +
                             "'; check the port (the dashboard server is on 29999) and the "
                             "address");
  }
}

DashboardClient::~DashboardClient() = default;

const std::string& DashboardClient::endpoint() const { return connection_->endpoint(); }

std::string DashboardClient::request(const std::string& command) {
  std::lock_guard lock(mutex_);
  return request_locked(command);
}

std::string DashboardClient::request_locked(const std::string& command) {
  if (command.find_first_of("\r\n") != std::string::npos) {
    // A line end inside would send a second command whose reply the next call would read.
    throw std::invalid_argument("dashboard command '" + trim(command) +
                                "' contains a line end; send one command per call");
  }
  const std::string& where = connection_->endpoint();
  if (connection_->is_shut_down()) {
    throw ConnectionError(ConnectionError::Kind::kClosed,
                          "dashboard command '" + command + "' to " + where +
                              ": the connection is closed (after quit or an earlier fault); "
                              "make a new DashboardClient to reconnect");
  }
  std::string reply;
  try {
    const auto deadline = Clock::now() + options_.reply_timeout;
    connection_->write_all(command + "\n", options_.reply_timeout);
    reply = trim(connection_->read_line(std::max(Millis(1), left_until(deadline))));
  } catch (const ConnectionError& e) {
    connection_->shutdown();
    std::string message = "dashboard command '" + command + "' to " + where + ": " + e.what();
    if (e.kind() == ConnectionError::Kind::kTimeout) {
      message +=
          "; the connection was closed so that a late reply cannot be taken for the "
          "answer to another command (make a new DashboardClient to reconnect)";
    }
    throw ConnectionError(e.kind(), message);
  }
  if (starts_with(reply, kLocalControlRefusal)) {
    throw DashboardError(Kind::kLocalControl,
                         "dashboard command '" + command + "' refused by " + where +
                             ": the robot is in Local Control. Switch the teach pendant to "
                             "Remote Control (the mode selector at the top right of the "
                             "pendant), then reconnect; the controller replied '" +
                             reply + "'");
  }
  return reply;
}

namespace {

[[noreturn]] void unexpected(const std::string& where, const std::string& command,
                             const std::string& reply, const std::string& expected) {
  std::string message = "dashboard command '" + command + "' to " + where + ": unexpected reply '" +
                        reply + "' (expected " + expected + ")";
  if (starts_with(reply, kNotUnderstood)) {
    message += "; the controller does not know this command (older PolyScope?)";
  }
  throw DashboardError(Kind::kUnexpectedReply, message);
}

[[noreturn]] void failed(const std::string& where, const std::string& command,
                         const std::string& reply, const std::string& hint) {
  throw DashboardError(Kind::kCommandFailed, "dashboard command '" + command + "' to " + where +
                                                 " failed: '" + reply + "'; " + hint);
}

}  // namespace

void DashboardClient::expect(const std::string& command, const std::string& expected) {
  const std::string reply = request(command);
  if (reply == expected) return;
  if (starts_with(reply, kFailedToExecute)) {
    failed(endpoint(), command, reply,
           "check the robot's state on the pendant (robotmode, safetymode)");
  }
  unexpected(endpoint(), command, reply, "'" + expected + "'");
}

void DashboardClient::power_on() { expect("power on", "Powering on"); }
void DashboardClient::power_off() { expect("power off", "Powering off"); }
void DashboardClient::brake_release() { expect("brake release", "Brake releasing"); }
void DashboardClient::stop() { expect("stop", "Stopped"); }
void DashboardClient::close_safety_popup() { expect("close safety popup", "closing safety popup"); }

void DashboardClient::pause() {
  const std::string reply = request("pause");
  if (reply == "Pausing program") return;
  if (starts_with(reply, kFailedToExecute)) {
    failed(endpoint(), "pause", reply, "pause needs a running program");
  }
  unexpected(endpoint(), "pause", reply, "'Pausing program'");
}

void DashboardClient::play() {
  const std::string reply = request("play");
  if (reply == "Starting program") return;
  if (starts_with(reply, kFailedToExecute)) {
    failed(endpoint(), "play", reply,
           "play needs a loaded program, the robot powered on with its brakes released "
           "(RUNNING) and no protective stop");
  }
  unexpected(endpoint(), "play", reply, "'Starting program'");
}

void DashboardClient::load(const std::string& program_file) {
  const std::string file = trim(program_file);
  if (file.empty()) throw std::invalid_argument("dashboard load: empty program file name");
  const std::string command = "load " + file;
  const std::string reply = request(command);
  constexpr std::string_view kLoading = "Loading program: ";
  if (starts_with(reply, kLoading)) {
    // The controller may echo the path it resolved (/programs/x.urp for x.urp).
    const std::string_view loaded = std::string_view(reply).substr(kLoading.size());
    if (loaded == file || (loaded.size() > file.size() && loaded.ends_with("/" + file))) return;
    unexpected(endpoint(), command, reply, "'Loading program: " + file + "'");
  }
  if (starts_with(reply, "File not found: ")) {
    throw DashboardError(Kind::kCommandFailed,
                         "dashboard command '" + command + "' to " + endpoint() +
                             ": the controller has no program file '" + file + "' (reply '" +
                             reply +
                             "'); check the name and that the file is in the controller's "
                             "program folder (/programs on a real robot)");
  }
  if (starts_with(reply, "Error while loading program")) {
    failed(endpoint(), command, reply, "the file '" + file + "' exists but cannot be loaded");
  }
  unexpected(endpoint(), command, reply,
             "'Loading program: " + file + "' or 'File not found: " + file + "'");
}

void DashboardClient::unlock_protective_stop() {
  const std::string command = "unlock protective stop";
  const std::string reply = request(command);
  if (reply == "Protective stop releasing") return;
  if (starts_with(reply, kUnlockRefusal)) {
    throw DashboardError(Kind::kUnlockTooEarly,
                         "dashboard command '" + command + "' to " + endpoint() +
                             " refused: less than 5 s since the protective stop; retry later "
                             "(reply '" +
                             reply + "')");
  }
  unexpected(endpoint(), command, reply, "'Protective stop releasing'");
}

DashboardClient::RobotMode DashboardClient::robotmode() {
  const std::string reply = request("robotmode");
  constexpr std::string_view kPrefix = "Robotmode: ";
  if (starts_with(reply, kPrefix)) {
    const std::string_view name = std::string_view(reply).substr(kPrefix.size());
    for (const auto& [text, mode] : kRobotModes) {
      if (text == name) return mode;
    }
  }
  unexpected(endpoint(), "robotmode", reply, "'Robotmode: <" + names_of(kRobotModes) + ">'");
}

DashboardClient::SafetyMode DashboardClient::safetymode() {
  const std::string reply = request("safetymode");
  constexpr std::string_view kPrefix = "Safetymode: ";
  if (starts_with(reply, kPrefix)) {
    const std::string_view name = std::string_view(reply).substr(kPrefix.size());
    for (const auto& [text, mode] : kSafetyModes) {
      if (text == name) return mode;
    }
  }
  unexpected(endpoint(), "safetymode", reply, "'Safetymode: <" + names_of(kSafetyModes) + ">'");
}

DashboardClient::ProgramState DashboardClient::program_state() {
  const std::string reply = request("programState");
  const std::size_t space = reply.find(' ');
  const std::string word = reply.substr(0, space);
  ProgramState out;
  if (word == "STOPPED") {
    out.state = ProgramState::State::kStopped;
  } else if (word == "PLAYING") {
    out.state = ProgramState::State::kPlaying;
  } else if (word == "PAUSED") {
    out.state = ProgramState::State::kPaused;
  } else {
    unexpected(endpoint(), "programState", reply, "'STOPPED|PLAYING|PAUSED <program>'");
  }
  if (space != std::string::npos) out.program = trim(std::string_view(reply).substr(space + 1));
  return out;
}

std::string DashboardClient::polyscope_version() {
  const std::string reply = request("PolyscopeVersion");
  if (!starts_with(reply, "URSoftware")) {
    unexpected(endpoint(), "PolyscopeVersion", reply, "'URSoftware <version> (<date>)'");
  }
  return reply;
}

bool DashboardClient::is_in_remote_control() {
  const std::string reply = request("is in remote control");
  if (reply == "true") return true;
  if (reply == "false") return false;
  if (starts_with(reply, kNotUnderstood)) return true;  // no Local/Remote mode: see the header
  unexpected(endpoint(), "is in remote control", reply, "'true' or 'false'");
}

bool DashboardClient::running() {
  const std::string reply = request("running");
  if (reply == "Program running: true") return true;
  if (reply == "Program running: false") return false;
  unexpected(endpoint(), "running", reply, "'Program running: true|false'");
}

std::optional<std::string> DashboardClient::get_loaded_program() {
  const std::string reply = request("get loaded program");
  if (reply == "No program loaded") return std::nullopt;
  constexpr std::string_view kPrefix = "Loaded program: ";
  if (starts_with(reply, kPrefix) && reply.size() > kPrefix.size()) {
    return reply.substr(kPrefix.size());
  }
  unexpected(endpoint(), "get loaded program", reply,
             "'Loaded program: <path>' or 'No program loaded'");
}

void DashboardClient::quit() {
  std::lock_guard lock(mutex_);
  const std::string reply = request_locked("quit");
  connection_->shutdown();
  if (reply != "Disconnected") unexpected(endpoint(), "quit", reply, "'Disconnected'");
}

void DashboardClient::bring_up(Millis timeout) {
  const auto deadline = Clock::now() + timeout;
  bool power_on_sent = false;
  bool brake_release_sent = false;
  for (;;) {
    const RobotMode mode = robotmode();
    switch (mode) {
      case RobotMode::kRunning:
        return;
      case RobotMode::kNoController:
      case RobotMode::kDisconnected:
        throw DashboardError(Kind::kWrongState,
                             "bring_up at " + endpoint() + ": robot mode " + to_string(mode) +
                                 ": the controller is not connected to the robot arm; wait for "
                                 "it to finish booting and check the arm's cable");
      case RobotMode::kConfirmSafety:
        throw DashboardError(Kind::kWrongState,
                             "bring_up at " + endpoint() +
                                 ": robot mode CONFIRM_SAFETY: confirm the safety configuration "
                                 "on the teach pendant first");
      case RobotMode::kBackdrive:
        throw DashboardError(Kind::kWrongState,
                             "bring_up at " + endpoint() +
                                 ": robot mode BACKDRIVE: leave backdrive mode on the teach "
                                 "pendant first");
      case RobotMode::kPowerOff:
        // Sent once: the arm may report POWER_OFF for a moment after the command.
        if (!power_on_sent) {
          power_on();
          power_on_sent = true;
        }
        break;
      case RobotMode::kIdle:
        if (!brake_release_sent) {
          brake_release();
          brake_release_sent = true;
        }
        break;
      case RobotMode::kBooting:
      case RobotMode::kPowerOn:
        break;  // on its way to IDLE
    }
    if (Clock::now() >= deadline) {
      const std::string sent = brake_release_sent ? " (power on and brake release sent)"
                               : power_on_sent    ? " (power on sent)"
                                                  : "";
      throw DashboardError(Kind::kTimeout, "bring_up at " + endpoint() + ": robot mode still " +
                                               to_string(mode) + sent + " after " +
                                               ms_text(timeout) + "; check the teach pendant");
    }
    nap(options_.poll_interval, deadline);
  }
}

bool DashboardClient::recover_protective_stop(Millis timeout) {
  const auto deadline = Clock::now() + timeout;
  SafetyMode mode = safetymode();
  if (mode == SafetyMode::kNormal || mode == SafetyMode::kReduced) return false;
  if (mode != SafetyMode::kProtectiveStop) {
    throw DashboardError(Kind::kWrongState,
                         std::string("recover_protective_stop at ") + endpoint() +
                             ": safety mode " + to_string(mode) +
                             " is not a protective stop; it must be cleared on the robot (teach "
                             "pendant, emergency stop buttons, safeguard inputs)");
  }
  for (;;) {
    try {
      unlock_protective_stop();
      break;
    } catch (const DashboardError& e) {
      if (e.kind() != Kind::kUnlockTooEarly) throw;
      if (left_until(deadline) <= Millis(0)) {
        throw DashboardError(Kind::kTimeout,
                             "recover_protective_stop at " + endpoint() +
                                 ": the controller still refused to unlock after " +
                                 ms_text(timeout) +
                                 " (it allows it 5 s after the stop; give a longer timeout)");
      }
      nap(kUnlockRetryInterval, deadline);
    }
  }
  close_safety_popup();
  for (;;) {
    mode = safetymode();
    if (mode == SafetyMode::kNormal || mode == SafetyMode::kReduced) return true;
    if (Clock::now() >= deadline) {
      throw DashboardError(Kind::kTimeout, std::string("recover_protective_stop at ") + endpoint() +
                                               ": safety mode still " + to_string(mode) +
                                               " after the unlock, " + ms_text(timeout) +
                                               " after the start");
    }
    nap(options_.poll_interval, deadline);
  }
}

}  // namespace drawerbench::robot
