#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/robot/force_source.hpp"
#include "core/robot/ring_buffer.hpp"
#include "core/robot/tcp_connection.hpp"

namespace drawerbench::robot {

struct FtStreamSourceOptions {
  std::string host;            // the robot controller running the Robotiq URCap
  std::uint16_t port = 63351;  // the URCap's stream port
  std::chrono::milliseconds connect_timeout{2000};
  // After the stream is lost: try again every retry_period until stop() (false: stay
  // disconnected, the fault in stats()).
  bool auto_reconnect = true;
  std::chrono::milliseconds retry_period{500};
  // No tuple for this long is reported in stats().last_error (the URCap streams at 100 Hz).
  std::chrono::milliseconds silence_timeout{500};
  std::size_t buffer_capacity = 4096;  // samples kept for take(); the oldest are dropped
};

// The Robotiq FT 300 URCap's ASCII stream on port 63351 of the controller, as a ForceSource in
// the sensor frame. start() connects (throwing ConnectionError naming host:port when it cannot);
// a reader thread parses the tuples (FtStreamParser) into a drop-oldest ring buffer and, when
// the connection is lost, reconnects every retry_period (counted in stats().reconnects). A new
// connection starts a new parser, so half a tuple from the old one is never glued to the new
// one. stop() shuts the socket down, which wakes the reader at once.
class FtStreamSource final : public ForceSource {
 public:
  explicit FtStreamSource(FtStreamSourceOptions options);
  ~FtStreamSource() override;
  FtStreamSource(const FtStreamSource&) = delete;
  FtStreamSource& operator=(const FtStreamSource&) = delete;

  std::string name() const override;
  WrenchFrame frame() const override { return WrenchFrame::kSensor; }
  void start() override;
  void stop() override;
  std::vector<ForceSample> take() override;
  std::optional<ForceSample> wait_next(std::chrono::milliseconds timeout) override;
  ForceSourceStats stats() const override;

 private:
  void run();
  // Reads one connection until it fails or stop(); returns the failure's message ("" on stop).
  std::string read_connection(TcpConnection& connection);
  // Waits up to retry_period (or until stop()) and tries to connect once.
  std::unique_ptr<TcpConnection> reconnect();
  void set_error(std::string message);

  FtStreamSourceOptions options_;
  RingBuffer<ForceSample> buffer_;
  std::thread reader_;
  std::chrono::steady_clock::time_point started_{};

  mutable std::mutex mutex_;  // guards what follows
  std::condition_variable stop_cv_;
  bool stopping_ = false;
  bool running_ = false;
  std::unique_ptr<TcpConnection> connection_;  // shut down by stop() to wake the reader
  std::uint64_t received_ = 0;
  std::uint64_t malformed_ = 0;
  std::uint64_t reconnects_ = 0;
  bool connected_ = false;
  std::string last_error_;
};

}  // namespace drawerbench::robot
