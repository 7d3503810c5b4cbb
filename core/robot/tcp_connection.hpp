#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace drawerbench::robot {

// A client connection failed: refused, timed out, reset, closed by the peer, or the peer sent
// something that cannot be the protocol. The message names the endpoint ("host:port"), what
// happened and, where one exists, what to check.
class ConnectionError : public std::runtime_error {
 public:
  enum class Kind { kConnect, kTimeout, kClosed, kIo, kProtocol };
  ConnectionError(Kind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

using Millis = std::chrono::milliseconds;

// A TCP client socket with a deadline on every operation, so no call can hang its caller:
// connect, write and read each take a timeout. Built on asio (resolution, connect, the socket)
// with poll() for the waits. One reader and one writer thread may use it at the same time;
// shutdown() may be called from any thread and wakes a blocked reader at once.
class TcpConnection {
 public:
  // Resolves host (a name or an address) and connects within `timeout`. Throws ConnectionError
  // (kConnect: refused or unreachable, kTimeout) naming host:port and the fix ("is the controller
  // on and is the address right?").
  static std::unique_ptr<TcpConnection> connect(const std::string& host, std::uint16_t port,
                                                Millis timeout, std::string_view what = {});
  ~TcpConnection();
  TcpConnection(const TcpConnection&) = delete;
  TcpConnection& operator=(const TcpConnection&) = delete;

  // Sends every byte or throws (kTimeout when the peer does not take them in time, kClosed, kIo).
  void write_all(std::span<const std::uint8_t> bytes, Millis timeout);
  void write_all(std::string_view text, Millis timeout);

  // Waits up to `timeout` for data and returns what arrived (at most n bytes), 0 on a timeout.
  // Throws kClosed when the peer closed the connection (or shutdown() was called), kIo on errors.
  std::size_t read_some(std::uint8_t* out, std::size_t n, Millis timeout);
  // Exactly n bytes within `timeout` in total, or throws (kTimeout names how many arrived).
  void read_exact(std::uint8_t* out, std::size_t n, Millis timeout);
  // One line ending in '\n' (returned without "\r\n"/"\n") within `timeout`; throws kTimeout, or
  // kProtocol when more than max_length bytes arrive without a line end.
  std::string read_line(Millis timeout, std::size_t max_length = 4096);

  // Ends both directions; a blocked read returns kClosed. Idempotent, thread-safe.
  void shutdown();
  bool is_shut_down() const;
  // "host:port" as given to connect(), for messages.
  const std::string& endpoint() const noexcept { return endpoint_; }
  // What this connection is for ("RTDE", "dashboard", ...), for messages; may be empty.
  const std::string& what() const noexcept { return what_; }
  int native_handle() const;

 private:
  struct Impl;
  explicit TcpConnection(std::unique_ptr<Impl> impl, std::string endpoint, std::string what);
  std::string describe() const;  // "RTDE connection to 127.0.0.1:30004"
  std::unique_ptr<Impl> impl_;
  std::string endpoint_;
  std::string what_;
  std::string line_buffer_;  // bytes read past the last line end by read_line()
};

}  // namespace drawerbench::robot
