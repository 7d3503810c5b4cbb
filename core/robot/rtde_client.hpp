#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/robot/ring_buffer.hpp"
#include "core/robot/rtde_protocol.hpp"
#include "core/robot/tcp_connection.hpp"

namespace drawerbench::robot {

// An RTDE request the controller refused, or a client used out of order. The message names the
// variables, the reply and the fix.
class RtdeError : public std::runtime_error {
 public:
  enum class Kind {
    kNotFound,     // a variable name the controller does not know
    kInUse,        // an input owned by a fieldbus or another RTDE client
    kRefused,      // version, start or pause refused; bad frequency
    kState,        // called in the wrong state (not connected, started, ...)
    kProtocol,     // the controller answered something that is not RTDE
    kDisconnected  // the connection dropped while waiting for a reply
  };
  RtdeError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

struct ControllerVersion {
  std::uint32_t major = 0, minor = 0, bugfix = 0, build = 0;
  // e-Series (PolyScope 5.x and later) publishes RTDE at up to 500 Hz; CB-series at 125 Hz.
  bool e_series() const { return major >= 5; }
  double max_frequency_hz() const { return e_series() ? 500.0 : 125.0; }
  // Registers 24-47 for external clients exist from 3.9 (CB) and 5.3 (e-Series).
  bool has_external_registers() const;
  std::string text() const;  // "5.11.1.108318"
};

struct OutputRecipe {
  std::uint8_t id = 0;  // as this client numbers it (stable across reconnects)
  std::vector<std::string> names;
  std::vector<rtde::DataType> types;
  double frequency_hz = 0.0;  // requested
  double rate_hz = 0.0;       // what the controller really sends (rounded like the controller)
  // Index of a variable in the package's values; throws std::out_of_range naming it.
  std::size_t index_of(const std::string& name) const;
};

struct InputRecipe {
  std::uint8_t id = 0;  // this client's number (stable across reconnects)
  std::vector<std::string> names;
  std::vector<rtde::DataType> types;
};

struct DataPackage {
  std::uint8_t recipe = 0;          // OutputRecipe::id
  double host_time_s = 0.0;         // receive time, seconds since the Unix epoch
  std::vector<rtde::Value> values;  // in recipe order
  template <typename T>
  const T& get(const OutputRecipe& r, const std::string& name) const {
    return std::get<T>(values.at(r.index_of(name)));
  }
};

struct RtdeTextMessage {
  std::uint8_t level = 3;  // 0 exception, 1 error, 2 warning, 3 info
  std::string source;
  std::string text;
  std::string level_name() const;
};

struct RtdeClientOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 30004;
  Millis connect_timeout{3000};
  Millis reply_timeout{2000};
  // Packages kept for consumers; when they do not keep up the oldest are dropped and counted.
  std::size_t buffer_capacity = 5000;  // 10 s at 500 Hz
  // After a connection drop: connect again and redo the whole handshake (versions, recipes,
  // start), as a real controller requires; recipe ids stay the same for the caller.
  bool auto_reconnect = false;
  Millis reconnect_period{500};
  // While started, no package for this long is reported (stats().last_error and a stall count).
  Millis stall_timeout{1000};
  std::uint16_t max_protocol_version = 2;  // asks for this one first, then falls back to 1
};

struct RtdeClientStats {
  std::uint64_t packages = 0;         // data packages received
  std::uint64_t dropped = 0;          // dropped from the buffer because nobody took them
  std::uint64_t controller_gaps = 0;  // packages the controller skipped (timestamp gaps)
  std::uint64_t reconnects = 0;
  std::uint64_t stalls = 0;  // times no package came within stall_timeout
  std::uint64_t bytes = 0;
  std::uint64_t malformed = 0;  // packets that could not be decoded (skipped)
  double reader_cpu_s = 0.0;    // CPU time of the reader thread
  bool connected = false;
  bool started = false;
  std::string last_error;
};

// The RTDE client (port 30004): protocol v2 with fallback to v1, the controller version, output
// recipes at 125/500 Hz (from the controller version unless asked otherwise), input recipes
// (registers 24-47 for external clients), start/pause, input packages, text messages. A reader
// thread runs from connect() to disconnect(): it takes every package off the socket into a
// bounded buffer at once and never waits for a consumer. Replies to requests pass through it too,
// so a text message can arrive at any moment. Thread-safe: one thread may consume packages while
// another sends inputs.
class RtdeClient {
 public:
  explicit RtdeClient(RtdeClientOptions options = {});
  ~RtdeClient();
  RtdeClient(const RtdeClient&) = delete;
  RtdeClient& operator=(const RtdeClient&) = delete;

  // Connects, negotiates the protocol version and reads the controller version. Throws
  // ConnectionError or RtdeError.
  void connect();
  // Pauses (if started), closes and joins the reader. Idempotent; the destructor calls it.
  void disconnect();
  bool connected() const;

  std::uint16_t protocol_version() const;
  ControllerVersion controller_version() const;
  // The rate output recipes get when none is given: 500 Hz on e-Series, 125 Hz on CB.
  double default_frequency_hz() const;

  // Before start(). frequency_hz 0: default_frequency_hz(). NOT_FOUND throws kNotFound naming
  // every unknown variable. On protocol v1 there is one output recipe (a second replaces it).
  OutputRecipe setup_outputs(const std::vector<std::string>& names, double frequency_hz = 0.0);
  // Before start(). IN_USE throws kInUse naming the inputs and who may own them.
  InputRecipe setup_inputs(const std::vector<std::string>& names);
  void start();
  void pause();
  bool started() const;

  // Writes an input package (any time after setup). Throws std::invalid_argument when the values
  // do not match the recipe's types (naming the variable), RtdeError when not connected.
  void send(const InputRecipe& recipe, const std::vector<rtde::Value>& values);

  // Consumers: never block the reader.
  std::vector<DataPackage> take_all();
  std::optional<DataPackage> wait_next(Millis timeout);
  std::optional<DataPackage> latest() const;  // the newest package seen (not consumed)
  std::vector<RtdeTextMessage> take_messages();

  RtdeClientStats stats() const;
  const RtdeClientOptions& options() const { return options_; }
  // Recipes as this client set them up.
  std::vector<OutputRecipe> output_recipes() const;

 private:
  struct Session;  // one TCP connection's protocol state
  void reader_loop();
  void handshake_locked(Session& s);  // version negotiation
  OutputRecipe request_outputs(Session& s, const OutputRecipe& want, std::size_t index);
  std::uint8_t request_inputs(Session& s, InputRecipe& want);  // fills want.types
  void request_start(Session& s);
  rtde::Packet request(Session& s, rtde::PacketType type, const std::vector<std::uint8_t>& payload);
  void on_packet(Session& s, rtde::Packet p);
  bool reconnect();
  void record_error(const std::string& message);
  std::shared_ptr<Session> session() const;

  RtdeClientOptions options_;
  mutable std::mutex mutex_;  // guards everything below except the buffers
  std::mutex request_mutex_;  // one request/reply exchange at a time
  std::shared_ptr<Session> session_;
  std::thread reader_;
  std::atomic<bool> stopping_{false};
  std::uint16_t protocol_ = 0;
  ControllerVersion version_;
  std::vector<OutputRecipe> outputs_;
  std::vector<InputRecipe> inputs_;
  bool started_ = false;
  RtdeClientStats stats_;
  std::optional<DataPackage> latest_;
  RingBuffer<DataPackage> packages_;
  RingBuffer<RtdeTextMessage> messages_{256};
  std::atomic<double> reader_cpu_s_{0.0};
};

}  // namespace drawerbench::robot
