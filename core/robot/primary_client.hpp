#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/robot/primary_protocol.hpp"
#include "core/robot/ring_buffer.hpp"
#include "core/robot/tcp_connection.hpp"

namespace drawerbench::robot {

// Something the controller said on the primary/secondary interface.
struct PrimaryEvent {
  enum class Kind {
    kProgramStarted,    // key message PROGRAM_XXX_STARTED (text: the program's name)
    kProgramStopped,    // key message PROGRAM_XXX_STOPPED
    kRuntimeException,  // compile or runtime error with line and column
    kText,              // textmsg() and other text messages
    kKey,               // other key messages
    kPopup,
    kSafetyMode,
    kErrorCode,
    kOther
  };
  Kind kind = Kind::kOther;
  double host_time_s = 0.0;  // receive time, seconds since the Unix epoch
  std::uint64_t timestamp_us = 0;
  std::string title;  // key message title
  std::string text;
  std::int32_t code = 0, line = 0, column = 0;
  // "line 3, column 5: compile_error_name_not_found:foo" and the like.
  std::string describe() const;
};

struct RobotStateSample {
  double host_time_s = 0.0;
  primary::RobotState state;
};

struct PrimaryClientOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 30001;  // 30002 secondary; 30011/30012 are their read-only twins
  Millis connect_timeout{3000};
  Millis write_timeout{2000};
  // How long connect() waits for the version message the controller sends first.
  Millis version_timeout{2000};
  bool auto_reconnect = false;
  Millis reconnect_period{500};
  std::size_t event_capacity = 1000;  // events kept for consumers (oldest dropped, counted)
};

struct PrimaryClientStats {
  std::uint64_t messages = 0;
  std::uint64_t robot_states = 0;
  std::uint64_t robot_messages = 0;
  std::uint64_t other_messages = 0;  // message types this client does not decode (skipped)
  std::uint64_t unknown_subpackages = 0;
  std::uint64_t malformed = 0;
  std::uint64_t events_dropped = 0;
  std::uint64_t reconnects = 0;
  bool connected = false;
  std::string last_error;
};

// What happened to a program sent with run_program().
struct ProgramRun {
  std::string name;  // from its `def name():` line
  bool started = false;
  bool stopped = false;
  bool timed_out = false;  // no start, or no stop, within the timeouts
  bool connection_lost = false;
  std::vector<PrimaryEvent> exceptions;  // compile or runtime errors
  std::vector<std::string> texts;        // textmsg() output, in order
  double duration_s = 0.0;               // started -> stopped
  bool ok() const { return started && stopped && exceptions.empty() && !connection_lost; }
  std::string summary() const;
};

// Checks a URScript program's layout as the controller wants it: every line ends in "\n", the
// first line is `def name():` or `sec name():` in column 1 and the last one `end` in column 1.
// Returns the program's name; throws std::invalid_argument naming the line and the fix.
std::string check_program_layout(const std::string& script);

// Client of the primary (30001) or secondary (30002) interface: sends URScript programs and reads
// what the controller broadcasts (robot state at 10 Hz, version message, key messages, runtime
// exceptions, text messages). A reader thread parses everything as it arrives; messages and
// sub-packages it does not know are skipped by their length. Thread-safe.
class PrimaryClient {
 public:
  explicit PrimaryClient(PrimaryClientOptions options = {});
  ~PrimaryClient();
  PrimaryClient(const PrimaryClient&) = delete;
  PrimaryClient& operator=(const PrimaryClient&) = delete;

  // Connects and waits for the version message. Throws ConnectionError.
  void connect();
  void disconnect();  // idempotent; the destructor calls it
  bool connected() const;

  std::optional<primary::RobotMessage> version() const;  // "URControl" 3.15 / 5.11 ...
  std::optional<RobotStateSample> latest_state() const;
  // Waits for a robot state newer than the call (the controller sends them at 10 Hz).
  std::optional<RobotStateSample> wait_state(Millis timeout) const;

  // Sends a program (or single URScript lines) as it is; throws ConnectionError.
  void send_script(const std::string& script);
  // Checks the layout, sends the program, and follows it: waits up to start_timeout for
  // PROGRAM_XXX_STARTED (a compile error ends the wait with the exception) and then up to
  // run_timeout for PROGRAM_XXX_STOPPED, collecting runtime exceptions and text messages.
  ProgramRun run_program(const std::string& script, Millis start_timeout, Millis run_timeout);

  std::vector<PrimaryEvent> take_events();
  std::optional<PrimaryEvent> wait_event(Millis timeout);

  PrimaryClientStats stats() const;

 private:
  void reader_loop();
  void on_message(primary::Message m);
  bool reconnect();

  PrimaryClientOptions options_;
  mutable std::mutex mutex_;
  mutable std::condition_variable state_changed_;
  std::shared_ptr<TcpConnection> conn_;
  std::mutex write_mutex_;
  std::thread reader_;
  std::atomic<bool> stopping_{false};
  std::optional<primary::RobotMessage> version_;
  std::optional<RobotStateSample> latest_;
  std::uint64_t state_serial_ = 0;
  PrimaryClientStats stats_;
  RingBuffer<PrimaryEvent> events_;
};

}  // namespace drawerbench::robot
