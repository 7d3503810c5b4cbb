#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "core/robot/ft300_protocol.hpp"

namespace drawerbench::sim {

// The URCap stream's format and parser live in core/robot (the client reads the same stream);
// these names keep the simulator's code and its users unchanged.
using robot::format_ft_stream_tuple;
using robot::FtStreamParser;
using robot::FtWrench;
using robot::parse_ft_stream_tuple;

struct FtStreamServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 63351;  // 0 = free port
  double rate_hz = 100.0;
  // A client whose send buffer stays full this long is dropped (others are not held up).
  double slow_client_timeout_s = 0.5;
  int socket_send_buffer_bytes = 0;  // SO_SNDBUF for each client (0: the system's default)
};

// Streams `source()` to every connected client every 1/rate_hz seconds (steady clock, absolute
// deadlines, so the rate does not drift). source() is called from one thread, once per period
// while at least one client is connected; each client gets the same tuple. Input from clients
// is read and ignored.
class FtStreamServer {
 public:
  using Source = std::function<FtWrench()>;

  explicit FtStreamServer(Source source, FtStreamServerOptions options = {});
  ~FtStreamServer();
  FtStreamServer(const FtStreamServer&) = delete;
  FtStreamServer& operator=(const FtStreamServer&) = delete;

  std::uint16_t port() const { return port_; }
  std::size_t client_count() const;
  std::uint64_t samples_published() const;  // ticks at which source() gave a sample
  std::uint64_t dropped_slow_clients() const;
  // Stops accepting, closes every connection, ends the clock thread. Idempotent.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint16_t port_ = 0;
};

}  // namespace drawerbench::sim
