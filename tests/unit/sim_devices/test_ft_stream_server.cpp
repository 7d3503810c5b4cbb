#include <gtest/gtest.h>

#include <asio.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/sim/devices/ft_stream_server.hpp"

using namespace drawerbench::sim;

namespace {

// Only a broken server waits this long; nothing asserts on time.
constexpr auto kDeadline = std::chrono::seconds(20);

// Values that print exactly with 6 decimals, so what is parsed back equals what was sent.
const FtWrench kWrench{1.5, -2.25, 3.0, 0.125, -0.5, 0.0625};

FtStreamServerOptions free_port(FtStreamServerOptions o = {}) {
  o.port = 0;
  return o;
}

struct StreamClient {
  asio::io_context io;
  asio::ip::tcp::socket socket{io};
  FtStreamParser parser;
  std::string raw;

  explicit StreamClient(std::uint16_t port, int receive_buffer = 0) {
    socket.open(asio::ip::tcp::v4());
    if (receive_buffer > 0) {
      socket.set_option(asio::socket_base::receive_buffer_size(receive_buffer));
    }
    socket.connect({asio::ip::make_address("127.0.0.1"), port});
    socket.non_blocking(true);
  }

  // Reads until `count` tuples have been parsed in all (or the deadline); returns them all.
  std::vector<FtWrench> read_tuples(std::size_t count) {
    std::vector<FtWrench> out;
    const auto deadline = std::chrono::steady_clock::now() + kDeadline;
    std::array<char, 4096> buf{};
    while (out.size() < count && std::chrono::steady_clock::now() < deadline) {
      asio::error_code ec;
      const std::size_t n = socket.read_some(asio::buffer(buf), ec);
      if (ec == asio::error::would_block || ec == asio::error::try_again) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      if (ec) break;
      raw.append(buf.data(), n);
      for (const auto& t : parser.feed(std::string_view(buf.data(), n))) out.push_back(t);
    }
    return out;
  }
};

void wait_for(const std::function<bool()>& condition) {
  const auto deadline = std::chrono::steady_clock::now() + kDeadline;
  while (!condition() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace

// The tuple format and FtStreamParser are tested with core/robot (tests/unit/robot/
// test_ft300_protocol.cpp), where they now live.

// ---------------------------------------------------------------------------------------------
// Server

TEST(FtStreamServer, StreamsTheSourcesWrenchAsUrcapTuples) {
  FtStreamServer server([] { return kWrench; }, free_port());
  ASSERT_NE(server.port(), 0);
  StreamClient c(server.port());
  const auto tuples = c.read_tuples(5);
  ASSERT_GE(tuples.size(), 5u);
  for (const auto& t : tuples) EXPECT_EQ(t, kWrench);
  EXPECT_EQ(c.parser.malformed_count(), 0u);
  // The raw bytes are whole tuples back to back, no line ends.
  const std::string one = format_ft_stream_tuple(kWrench);
  ASSERT_GE(c.raw.size(), 5 * one.size());
  EXPECT_EQ(c.raw.substr(0, one.size()), one);
  EXPECT_EQ(c.raw.find('\n'), std::string::npos);
  EXPECT_GE(server.samples_published(), 5u);
}

TEST(FtStreamServer, EachClientGetsTheCurrentSample) {
  std::atomic<int> counter{0};
  FtStreamServer server(
      [&] {
        const double k = ++counter;
        return FtWrench{k, -k, 0.5 * k, 0.0, 0.0, 0.0};
      },
      free_port());
  StreamClient a(server.port());
  StreamClient b(server.port());
  const auto ta = a.read_tuples(5);
  const auto tb = b.read_tuples(5);
  ASSERT_GE(ta.size(), 5u);
  ASSERT_GE(tb.size(), 5u);
  for (const auto* ts : {&ta, &tb}) {
    double last = 0.0;
    for (const auto& t : *ts) {
      EXPECT_GT(t[0], last);  // newer samples only, in order
      EXPECT_EQ(t[1], -t[0]);
      EXPECT_EQ(t[2], 0.5 * t[0]);
      EXPECT_EQ(t[0], std::floor(t[0]));  // a value the source produced
      last = t[0];
    }
  }
}

TEST(FtStreamServer, ANonReadingClientIsDroppedWithoutHoldingUpOthers) {
  FtStreamServerOptions o;
  o.rate_hz = 1000.0;  // fills the buffers fast
  o.socket_send_buffer_bytes = 4096;
  o.slow_client_timeout_s = 0.5;
  FtStreamServer server([] { return kWrench; }, free_port(o));
  StreamClient sleeper(server.port(), 4096);  // never reads
  StreamClient reader(server.port());
  wait_for([&] { return server.client_count() == 2; });
  // The reader keeps reading while the sleeper's buffers fill up.
  const auto deadline = std::chrono::steady_clock::now() + kDeadline;
  std::size_t before_drop = 0;
  while (server.dropped_slow_clients() == 0 && std::chrono::steady_clock::now() < deadline) {
    before_drop += reader.read_tuples(10).size();
  }
  EXPECT_EQ(server.dropped_slow_clients(), 1u);
  EXPECT_GT(before_drop, 0u);
  wait_for([&] { return server.client_count() == 1; });
  EXPECT_EQ(server.client_count(), 1u);
  // The reader still gets tuples after the drop.
  const auto after = reader.read_tuples(5);
  EXPECT_GE(after.size(), 5u);
  EXPECT_EQ(reader.parser.malformed_count(), 0u);
}

TEST(FtStreamServer, ASourceThatFailsSendsNothingBad) {
  std::atomic<int> calls{0};
  FtStreamServer server(
      [&]() -> FtWrench {
        const int k = ++calls;
        if (k % 2 == 0) throw std::runtime_error("sensor read failed");
        if (k % 3 == 0) return {std::nan(""), 0, 0, 0, 0, 0};
        return kWrench;
      },
      free_port());
  StreamClient c(server.port());
  const auto tuples = c.read_tuples(3);
  ASSERT_GE(tuples.size(), 3u);
  for (const auto& t : tuples) EXPECT_EQ(t, kWrench);
  EXPECT_EQ(c.parser.malformed_count(), 0u);
}

TEST(FtStreamServer, StopClosesTheStream) {
  FtStreamServer server([] { return kWrench; }, free_port());
  StreamClient c(server.port());
  ASSERT_GE(c.read_tuples(1).size(), 1u);
  server.stop();
  server.stop();  // idempotent
  // Drain what is left; then the connection reads EOF.
  c.read_tuples(1000000);
  asio::error_code ec;
  std::array<char, 16> buf{};
  c.socket.read_some(asio::buffer(buf), ec);
  EXPECT_TRUE(ec == asio::error::eof || ec == asio::error::connection_reset) << ec.message();
}

TEST(FtStreamServer, RejectsBadOptions) {
  FtStreamServerOptions o = free_port();
  o.rate_hz = 0.0;
  EXPECT_THROW(FtStreamServer([] { return kWrench; }, o), std::invalid_argument);
  o.rate_hz = std::nan("");
  EXPECT_THROW(FtStreamServer([] { return kWrench; }, o), std::invalid_argument);
  EXPECT_THROW(FtStreamServer(FtStreamServer::Source{}, free_port()), std::invalid_argument);
}
