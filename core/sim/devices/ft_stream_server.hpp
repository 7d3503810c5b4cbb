#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace drawerbench::sim {

// One FT 300 sample: Fx, Fy, Fz (N), Mx, My, Mz (Nm), sensor frame.
using FtWrench = std::array<double, 6>;

// The Robotiq FT 300 URCap's ASCII stream as the controller serves it on port 63351: one tuple
// "(Fx , Fy , Fz , Mx , My , Mz)" per sample, each value fixed-point with 6 decimals, the values
// separated by " , ", no line end between tuples. Sources of the format: README.md.
std::string format_ft_stream_tuple(const FtWrench& wrench);

// Parses exactly one tuple (surrounding whitespace allowed): '(' then six finite decimal numbers
// separated by ',' (spaces or tabs around them allowed) then ')'. Anything else - a missing or
// extra value, an empty field, text, a '+' sign, nan/inf, trailing characters - gives nullopt.
std::optional<FtWrench> parse_ft_stream_tuple(std::string_view text);

// Incremental parser for the stream: feed the bytes as they arrive (any split), get the tuples
// they complete. Whitespace between tuples is skipped; a malformed tuple, or bytes outside
// parentheses, are counted and skipped (parsing resumes at the next '(').
class FtStreamParser {
 public:
  explicit FtStreamParser(std::size_t max_tuple_length = 256);
  std::vector<FtWrench> feed(std::string_view bytes);
  std::size_t malformed_count() const { return malformed_; }
  std::size_t tuple_count() const { return tuples_; }
  void reset();

 private:
  void reject();
  std::size_t max_length_;
  std::string pending_;  // the tuple being read, from its '('
  bool in_tuple_ = false;
  bool in_junk_ = false;  // inside a run of bytes outside any tuple (counted once)
  std::size_t malformed_ = 0;
  std::size_t tuples_ = 0;
};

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
