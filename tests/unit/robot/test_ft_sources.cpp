#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>
#include "tests/support/loopback.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/robot/ft300_protocol.hpp"
#include "core/robot/ft300_serial_source.hpp"
#include "core/robot/ft_stream_source.hpp"
#include "core/sim/devices/ft_stream_server.hpp"

using namespace drawerbench::robot;
using drawerbench::sim::FtStreamServer;
using drawerbench::sim::FtStreamServerOptions;
using std::chrono::milliseconds;

namespace {

// Only a broken source or server waits this long; nothing asserts on time.
constexpr auto kDeadline = std::chrono::seconds(20);

bool wait_for(const std::function<bool()>& condition) {
  const auto deadline = std::chrono::steady_clock::now() + kDeadline;
  while (!condition()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return true;
}

FtStreamServerOptions on_port(std::uint16_t port) {
  FtStreamServerOptions o;
  o.port = port;
  return o;
}

FtStreamSourceOptions source_options(std::uint16_t port) {
  FtStreamSourceOptions o;
  o.host = "127.0.0.1";
  o.port = port;
  o.retry_period = milliseconds(50);
  return o;
}

// A loopback listener written with POSIX sockets: sends `payload` to each client it accepts,
// then keeps the connection open and silent until destroyed.
class ScriptedServer {
 public:
  explicit ScriptedServer(std::string payload) : payload_(std::move(payload)) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(fd_, 4) != 0) {
      throw std::runtime_error("ScriptedServer: cannot listen");
    }
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] {
      while (!stop_.load()) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 20) <= 0) continue;
        const int c = ::accept(fd_, nullptr, nullptr);
        if (c < 0) continue;
        clients_.push_back(c);
        (void)::send(c, payload_.data(), payload_.size(), MSG_NOSIGNAL);
      }
    });
  }
  ~ScriptedServer() {
    stop_ = true;
    thread_.join();
    for (const int c : clients_) ::close(c);
    ::close(fd_);
  }
  std::uint16_t port() const { return port_; }

 private:
  std::string payload_;
  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::vector<int> clients_;  // only the server thread touches it until the destructor
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// FtStreamSource (URCap stream)

TEST(FtStreamSource, ReadsTheSimulatorsStream) {
  std::atomic<int> counter{0};
  FtStreamServer server(
      [&] {
        const double k = ++counter;
        return FtWrench{k, -k, 0.5, 0.125, -0.25, 0.0625};
      },
      on_port(0));
  FtStreamSource source(source_options(server.port()));
  EXPECT_EQ(source.frame(), WrenchFrame::kSensor);
  EXPECT_EQ(source.name(), "FT 300 URCap stream at 127.0.0.1:" + std::to_string(server.port()));
  source.start();
  source.start();  // already running: nothing happens
  const auto first = source.wait_next(kDeadline);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->wrench[1], -first->wrench[0]);
  EXPECT_EQ(first->wrench[2], 0.5);
  EXPECT_EQ(first->wrench[5], 0.0625);
  EXPECT_GT(first->host_time_s, 1.6e9);  // the Unix epoch, not uptime
  ASSERT_TRUE(wait_for([&] { return source.stats().received >= 5; }));
  const auto rest = source.take();
  ASSERT_FALSE(rest.empty());
  double last = first->wrench[0];
  for (const auto& s : rest) {
    EXPECT_GT(s.wrench[0], last);  // in order, none twice
    last = s.wrench[0];
  }
  const auto stats = source.stats();
  EXPECT_TRUE(stats.connected);
  EXPECT_EQ(stats.malformed, 0u);
  EXPECT_EQ(stats.reconnects, 0u);
  EXPECT_EQ(stats.dropped, 0u);
  source.stop();
  source.stop();  // idempotent
  EXPECT_FALSE(source.stats().connected);
  EXPECT_FALSE(source.wait_next(milliseconds(10)));
}

TEST(FtStreamSource, ReconnectsWhenTheServerComesBack) {
  auto server =
      std::make_unique<FtStreamServer>([] { return FtWrench{1, 2, 3, 0, 0, 0}; }, on_port(0));
  const std::uint16_t port = server->port();
  FtStreamSource source(source_options(port));
  source.start();
  ASSERT_TRUE(source.wait_next(kDeadline));
  server.reset();  // killed mid-stream
  ASSERT_TRUE(wait_for([&] { return !source.stats().connected; }));
  EXPECT_NE(source.stats().last_error.find("127.0.0.1:" + std::to_string(port)), std::string::npos)
      << source.stats().last_error;
  EXPECT_EQ(source.stats().reconnects, 0u);
  // A new server on the same port, with other values.
  server =
      std::make_unique<FtStreamServer>([] { return FtWrench{7, 8, 9, 0, 0, 0}; }, on_port(port));
  ASSERT_TRUE(wait_for([&] { return source.stats().reconnects == 1; }));
  EXPECT_TRUE(source.stats().connected);
  bool from_new = false;
  const auto deadline = std::chrono::steady_clock::now() + kDeadline;
  while (!from_new && std::chrono::steady_clock::now() < deadline) {
    const auto s = source.wait_next(milliseconds(100));
    from_new = s && s->wrench[0] == 7.0;
  }
  EXPECT_TRUE(from_new);
  EXPECT_EQ(source.stats().malformed, 0u);
}

TEST(FtStreamSource, WithoutAutoReconnectStaysDown) {
  auto server = std::make_unique<FtStreamServer>([] { return FtWrench{}; }, on_port(0));
  auto o = source_options(server->port());
  o.auto_reconnect = false;
  FtStreamSource source(o);
  source.start();
  ASSERT_TRUE(source.wait_next(kDeadline));
  server->stop();
  ASSERT_TRUE(wait_for([&] { return !source.stats().connected; }));
  EXPECT_FALSE(source.stats().last_error.empty());
  EXPECT_EQ(source.stats().reconnects, 0u);
  source.stop();
}

TEST(FtStreamSource, CountsGarbageReportsSilenceAndStopsPromptly) {
  ScriptedServer server("junk(1,2,3,4,5,6)(1,2)(7 , 8 , 9 , 10 , 11 , 12)");
  auto o = source_options(server.port());
  o.silence_timeout = milliseconds(100);
  FtStreamSource source(o);
  source.start();
  ASSERT_TRUE(wait_for([&] { return source.stats().received == 2; }));
  const auto samples = source.take();
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[0].wrench, (FtWrench{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(samples[1].wrench, (FtWrench{7, 8, 9, 10, 11, 12}));
  EXPECT_EQ(source.stats().malformed, 2u);  // the junk run and the short tuple
  // The server now stays silent (connected): reported, not a disconnection.
  ASSERT_TRUE(wait_for([&] {
    return source.stats().last_error.find("no tuple for 100 ms") != std::string::npos;
  })) << source.stats().last_error;
  EXPECT_TRUE(source.stats().connected);
  source.stop();  // must not wait for data that never comes (the test's timeout guards this)
  EXPECT_FALSE(source.stats().connected);
}

TEST(FtStreamSource, CountsWhatASlowConsumerLoses) {
  FtStreamServer server([] { return FtWrench{1, 1, 1, 0, 0, 0}; }, on_port(0));
  auto o = source_options(server.port());
  o.buffer_capacity = 2;
  FtStreamSource source(o);
  source.start();
  ASSERT_TRUE(wait_for([&] { return source.stats().received >= 10; }));
  source.stop();
  const auto kept = source.take();
  const auto stats = source.stats();
  EXPECT_EQ(kept.size(), 2u);
  EXPECT_EQ(stats.dropped, stats.received - 2);
}

TEST(FtStreamSource, RefusedConnectionNamesTheEndpoint) {
  const std::uint16_t port = drawerbench::test::unused_loopback_port();
  FtStreamSource source(source_options(port));
  try {
    source.start();
    FAIL() << "connected to a closed port";
  } catch (const ConnectionError& e) {
    EXPECT_EQ(e.kind(), ConnectionError::Kind::kConnect);
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(port)), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(source.stats().connected);
  EXPECT_THROW(FtStreamSource(FtStreamSourceOptions{}), std::invalid_argument);  // no host
}

// ---------------------------------------------------------------------------------------------
// Ft300SerialSource (direct serial, over a pseudo-terminal)

namespace {

// The test's end of a pty pair plays the sensor; the source opens the slave by its path.
struct FakeSensorPort {
  int master = -1;
  int slave = -1;
  std::string path;

  FakeSensorPort() {
    std::array<char, 128> name{};
    if (::openpty(&master, &slave, name.data(), nullptr, nullptr) != 0) {
      throw std::runtime_error("openpty failed");
    }
    path = name.data();
    termios tio{};
    ::tcgetattr(slave, &tio);
    ::cfmakeraw(&tio);  // no echo back to the "sensor" before the source sets raw mode itself
    ::tcsetattr(slave, TCSANOW, &tio);
    ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  }
  ~FakeSensorPort() {
    if (master >= 0) ::close(master);
    ::close(slave);
  }
  FakeSensorPort(const FakeSensorPort&) = delete;
  FakeSensorPort& operator=(const FakeSensorPort&) = delete;

  // Reads from the master until `n` bytes or the deadline.
  std::vector<std::uint8_t> read(std::size_t n) {
    std::vector<std::uint8_t> out;
    const auto deadline = std::chrono::steady_clock::now() + kDeadline;
    while (out.size() < n && std::chrono::steady_clock::now() < deadline) {
      pollfd p{master, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      std::array<std::uint8_t, 256> buf{};
      const ssize_t k = ::read(master, buf.data(), std::min(buf.size(), n - out.size()));
      if (k > 0) out.insert(out.end(), buf.begin(), buf.begin() + k);
    }
    return out;
  }
  // Everything that arrives until the line has been quiet for a while.
  std::vector<std::uint8_t> drain() {
    std::vector<std::uint8_t> out;
    for (;;) {
      pollfd p{master, POLLIN, 0};
      if (::poll(&p, 1, 200) <= 0) return out;
      std::array<std::uint8_t, 256> buf{};
      const ssize_t k = ::read(master, buf.data(), buf.size());
      if (k <= 0) return out;
      out.insert(out.end(), buf.begin(), buf.begin() + k);
    }
  }
  void write(const std::vector<std::uint8_t>& bytes) {
    std::size_t sent = 0;
    const auto deadline = std::chrono::steady_clock::now() + kDeadline;
    while (sent < bytes.size() && std::chrono::steady_clock::now() < deadline) {
      const ssize_t k = ::write(master, bytes.data() + sent, bytes.size() - sent);
      if (k > 0) sent += static_cast<std::size_t>(k);
    }
  }
};

std::vector<std::uint8_t> frame_bytes(const FtWrench& w) {
  const auto f = encode_ft300_stream_frame(w);
  return {f.begin(), f.end()};
}

void append(std::vector<std::uint8_t>& out, const std::vector<std::uint8_t>& more) {
  out.insert(out.end(), more.begin(), more.end());
}

}  // namespace

TEST(Ft300SerialSource, StartsTheStreamParsesFramesAndStops) {
  FakeSensorPort port;
  Ft300SerialSourceOptions o;
  o.device = port.path;
  o.stop_stream_duration = milliseconds(60);
  o.silence_timeout = milliseconds(100);
  Ft300SerialSource source(o);
  EXPECT_EQ(source.name(), "FT 300 serial at " + port.path);
  EXPECT_EQ(source.frame(), WrenchFrame::kSensor);
  source.start();

  // The start request: FC16 to slave 9, register 410 = 0x0200, with a valid CRC.
  const auto request = port.read(11);
  ASSERT_EQ(request.size(), 11u);
  EXPECT_EQ(request, ft300_start_stream_request());
  EXPECT_EQ(request[0], 0x09);
  EXPECT_EQ(request[1], 0x10);
  EXPECT_EQ((request[2] << 8) | request[3], 410);
  EXPECT_EQ((request[7] << 8) | request[8], 0x0200);
  EXPECT_EQ(crc16_modbus(request), 0);

  // The sensor answers, then streams: a good frame, garbage, a corrupted frame, two good ones
  // (the last split across writes).
  const FtWrench a{12.34, -5.67, 100.0, 1.234, -0.5, 0.001};
  const FtWrench b{-327.68, 0.01, 0.0, -32.768, 32.767, 0.0};
  std::vector<std::uint8_t> stream = modbus_rtu_write_registers_reply(9, 410, 1);
  append(stream, frame_bytes(a));
  append(stream, {0x13, 0x37, 0x20, 0x99});
  auto corrupted = frame_bytes(b);
  corrupted[9] ^= 0xFF;
  append(stream, corrupted);
  append(stream, frame_bytes(b));
  const auto last = frame_bytes(a);
  append(stream, std::vector<std::uint8_t>(last.begin(), last.begin() + 7));
  port.write(stream);
  port.write(std::vector<std::uint8_t>(last.begin() + 7, last.end()));

  ASSERT_TRUE(wait_for([&] { return source.stats().received == 3; })) << source.stats().received;
  const auto samples = source.take();
  ASSERT_EQ(samples.size(), 3u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_DOUBLE_EQ(samples[0].wrench[i], a[i]) << i;
    EXPECT_DOUBLE_EQ(samples[1].wrench[i], b[i]) << i;
    EXPECT_DOUBLE_EQ(samples[2].wrench[i], a[i]) << i;
  }
  // The garbage run and the bad CRC; the sensor's reply is not counted.
  EXPECT_EQ(source.stats().malformed, 2u);
  EXPECT_TRUE(source.stats().connected);
  ASSERT_TRUE(wait_for([&] {
    return source.stats().last_error.find("no frame for 100 ms") != std::string::npos;
  })) << source.stats().last_error;

  source.stop();
  EXPECT_FALSE(source.stats().connected);
  // stop() sent a run of 0xFF bytes (and nothing else) so the sensor leaves streaming mode.
  const auto stop_bytes = port.drain();
  ASSERT_FALSE(stop_bytes.empty());
  for (const auto byte : stop_bytes) EXPECT_EQ(byte, 0xFF);
  source.stop();  // idempotent
}

TEST(Ft300SerialSource, FramesWithoutTheReplyAreParsedToo) {
  FakeSensorPort port;
  Ft300SerialSourceOptions o;
  o.device = port.path;
  o.stop_stream_duration = milliseconds(0);
  Ft300SerialSource source(o);
  source.start();
  ASSERT_EQ(port.read(11).size(), 11u);
  // A sensor already streaming (or one that does not answer): the first byte is a frame header.
  port.write(frame_bytes({1, 2, 3, 0.1, 0.2, 0.3}));
  const auto s = source.wait_next(kDeadline);
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->wrench[2], 3.0);
  EXPECT_DOUBLE_EQ(s->wrench[5], 0.3);
  EXPECT_EQ(source.stats().malformed, 0u);
}

TEST(Ft300SerialSource, ErrorsNameTheDeviceAndTheFix) {
  Ft300SerialSourceOptions o;
  o.device = "/dev/drawerbench-no-such-tty";
  Ft300SerialSource missing(o);
  try {
    missing.start();
    FAIL() << "opened a missing device";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("/dev/drawerbench-no-such-tty does not exist"), std::string::npos) << m;
  }
  // A regular file is not a serial device.
  const auto file = std::filesystem::temp_directory_path() /
                    ("drawerbench_not_a_tty_" + std::to_string(::getpid()));
  std::ofstream(file) << "x";
  o.device = file.string();
  Ft300SerialSource regular(o);
  try {
    regular.start();
    FAIL() << "a regular file passed for a tty";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is not a serial device"), std::string::npos) << e.what();
  }
  if (::geteuid() != 0) {  // root opens anything: only an unprivileged run can see EACCES
    std::filesystem::permissions(file, std::filesystem::perms::none);
    try {
      regular.start();
      FAIL() << "opened a file without permission";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("dialout group"), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove(file);
  const std::string denied = describe_serial_open_error("/dev/ttyUSB0", EACCES);
  EXPECT_NE(denied.find("/dev/ttyUSB0"), std::string::npos);
  EXPECT_NE(denied.find("add yourself to the dialout group"), std::string::npos);
  EXPECT_NE(describe_serial_open_error("/dev/ttyUSB3", EBUSY).find("/dev/ttyUSB3 is busy"),
            std::string::npos);
  EXPECT_THROW(Ft300SerialSource(Ft300SerialSourceOptions{}), std::invalid_argument);
}

TEST(Ft300SerialSource, ALostDeviceIsReported) {
  FakeSensorPort port;
  Ft300SerialSourceOptions o;
  o.device = port.path;
  o.stop_stream_duration = milliseconds(20);
  Ft300SerialSource source(o);
  source.start();
  ASSERT_EQ(port.read(11).size(), 11u);
  EXPECT_TRUE(source.stats().connected);
  // Closing the pty's master hangs the line up, as unplugging the USB adapter does.
  ::close(port.master);
  port.master = -1;
  ASSERT_TRUE(wait_for([&] { return !source.stats().connected; }));
  EXPECT_NE(source.stats().last_error.find(port.path), std::string::npos)
      << source.stats().last_error;
  source.stop();  // returns although the stop bytes cannot be delivered
}
