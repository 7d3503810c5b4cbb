#include <arpa/inet.h>
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include "tests/support/loopback.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "core/robot/robotiq_gripper_client.hpp"
#include "core/sim/devices/robotiq_gripper.hpp"
#include "core/sim/devices/robotiq_modbus_server.hpp"

using namespace drawerbench::robot;
using drawerbench::sim::RobotiqGripper;
using drawerbench::sim::RobotiqGripperOptions;
using drawerbench::sim::RobotiqModbusServer;
using drawerbench::sim::RobotiqModbusServerOptions;
using std::chrono::milliseconds;

namespace {

// Only a broken client or server waits this long; nothing asserts on time.
constexpr milliseconds kWait{20000};

using Contacts = std::array<std::optional<double>, 3>;

// The simulated gripper with its Modbus server and a thread that plays the controller's cycle:
// step(0.01, contacts) every 10 ms, the contacts chosen by the test.
class SimGripper {
 public:
  SimGripper() : gripper_(options()), server_(gripper_, server_options()) {
    stepper_ = std::thread([this] {
      while (!stop_.load()) {
        Contacts c;
        {
          std::lock_guard lock(mutex_);
          c = contacts_;
        }
        gripper_.step(0.01, c);
        std::this_thread::sleep_for(milliseconds(10));
      }
    });
  }
  ~SimGripper() {
    stop_ = true;
    stepper_.join();
    server_.stop();
  }
  void set_contacts(const Contacts& c) {
    std::lock_guard lock(mutex_);
    contacts_ = c;
  }
  std::uint16_t port() const { return server_.port(); }
  RobotiqGripper& model() { return gripper_; }

  RobotiqGripperClientOptions client_options() const {
    RobotiqGripperClientOptions o;
    o.host = "127.0.0.1";
    o.port = port();
    o.response_timeout = milliseconds(2000);
    return o;
  }

 private:
  static RobotiqGripperOptions options() {
    RobotiqGripperOptions o;
    o.activation_time_s = 0.2;
    o.mode_change_time_s = 0.2;
    o.min_speed_counts_per_s = 200.0;
    o.max_speed_counts_per_s = 1000.0;
    return o;
  }
  static RobotiqModbusServerOptions server_options() {
    RobotiqModbusServerOptions o;
    o.port = 0;
    return o;
  }

  RobotiqGripper gripper_;
  RobotiqModbusServer server_;
  std::mutex mutex_;
  Contacts contacts_{};
  std::atomic<bool> stop_{false};
  std::thread stepper_;
};

// A TCP listener on loopback that accepts connections and never sends a byte (or sends
// `reply` once per request it sees), written with POSIX sockets so nothing of Modbus is in it.
class SilentServer {
 public:
  explicit SilentServer(std::string reply = {}) : reply_(std::move(reply)) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(fd_, 4) != 0) {
      throw std::runtime_error("SilentServer: cannot listen");
    }
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~SilentServer() {
    stop_ = true;
    thread_.join();
    for (const int c : clients_) ::close(c);
    ::close(fd_);
  }
  std::uint16_t port() const { return port_; }

 private:
  void run() {
    while (!stop_.load()) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) > 0) {
        const int c = ::accept(fd_, nullptr, nullptr);
        if (c >= 0) clients_.push_back(c);
      }
      for (const int c : clients_) {
        pollfd q{c, POLLIN, 0};
        if (::poll(&q, 1, 0) <= 0) continue;
        char buf[512];
        if (::recv(c, buf, sizeof buf, MSG_DONTWAIT) > 0 && !reply_.empty()) {
          (void)::send(c, reply_.data(), reply_.size(), MSG_NOSIGNAL);
        }
      }
    }
  }
  std::string reply_;
  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::vector<int> clients_;  // only the server thread touches it until the destructor
};

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

TEST(GripperStatus, DecodesTheManualsGripCompletedReading) {
  // The manual's "grip completed" reading: B9 EA 00 FF BC 00 00 C1 00 00 BD 00 00 89 00 00.
  const std::array<std::uint8_t, 16> raw{0xB9, 0xEA, 0x00, 0xFF, 0xBC, 0x00, 0x00, 0xC1,
                                         0x00, 0x00, 0xBD, 0x00, 0x00, 0x89, 0x00, 0x00};
  const GripperStatus s = GripperStatus::decode(raw);
  EXPECT_TRUE(s.activated);
  EXPECT_EQ(s.mode, GraspMode::kBasic);
  EXPECT_TRUE(s.go_to);
  EXPECT_EQ(s.init_status, 3);
  EXPECT_EQ(s.motion_status, 2);  // all stopped early
  EXPECT_TRUE(s.ready());
  for (const auto& f : s.fingers) EXPECT_EQ(f.object, AxisObject::kContactClosing);
  EXPECT_EQ(s.scissor.object, AxisObject::kAtRequest);
  EXPECT_EQ(s.fault, 0);
  EXPECT_EQ(s.fingers[0].requested, 0xFF);
  EXPECT_EQ(s.fingers[0].position, 0xBC);
  EXPECT_EQ(s.fingers[1].position, 0xC1);
  EXPECT_EQ(s.fingers[2].position, 0xBD);
  EXPECT_EQ(s.scissor.position, 0x89);
  EXPECT_NE(s.describe().find("gSTA 2 (all fingers stopped early)"), std::string::npos)
      << s.describe();
}

TEST(GripperStatus, NamesEveryFaultOfTheManual) {
  EXPECT_NE(robotiq_fault_text(0x07).find("activation bit must be set"), std::string::npos);
  EXPECT_NE(robotiq_fault_text(0x0F).find("automatic release completed"), std::string::npos);
  for (const int code : {0x05, 0x06, 0x07, 0x09, 0x0A, 0x0B, 0x0D, 0x0E, 0x0F}) {
    EXPECT_EQ(robotiq_fault_text(static_cast<std::uint8_t>(code)).find("not listed"),
              std::string::npos)
        << code;
  }
  EXPECT_NE(robotiq_fault_text(0x42).find("not listed"), std::string::npos);
  EXPECT_TRUE(robotiq_fault_is_major(0x0F));
  EXPECT_FALSE(robotiq_fault_is_major(0x07));
}

TEST(RobotiqGripperClient, ActivatesOpensAndClosesWithoutAnObject) {
  SimGripper sim;
  RobotiqGripperClient client(sim.client_options());
  client.connect();
  EXPECT_TRUE(client.connected());
  EXPECT_FALSE(client.status().activated);
  client.activate(kWait);
  EXPECT_TRUE(sim.model().activated());
  const GripperStatus s = client.status();
  EXPECT_TRUE(s.ready());
  EXPECT_EQ(s.fault, 0);
  client.activate(kWait);  // already ready: nothing to do
  EXPECT_TRUE(client.status().ready());

  client.close(255, 100);
  const GripResult closed = client.wait_until_stopped(kWait);
  EXPECT_FALSE(closed.object_held);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_FALSE(closed.stopped_on_object[i]) << i;
    EXPECT_EQ(closed.positions[i], 255) << i;
    EXPECT_EQ(closed.status.fingers[i].object, AxisObject::kAtRequest) << i;
  }
  EXPECT_EQ(closed.status.motion_status, 3);

  client.open();
  const GripResult opened = client.wait_until_stopped(kWait);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(opened.positions[i], 0) << i;
  EXPECT_FALSE(opened.object_held);
}

TEST(RobotiqGripperClient, ClosingOnAnObjectReportsTheContactsAndTheHold) {
  SimGripper sim;
  RobotiqGripperClient client(sim.client_options());
  client.connect();
  client.activate(kWait);
  // Fingers A and B meet the object; C closes past it.
  sim.set_contacts({120.0, 130.0, std::nullopt});
  client.close(200, 255);
  const GripResult r = client.wait_until_stopped(kWait);
  EXPECT_TRUE(r.object_held);
  EXPECT_TRUE(r.stopped_on_object[0]);
  EXPECT_TRUE(r.stopped_on_object[1]);
  EXPECT_FALSE(r.stopped_on_object[2]);
  EXPECT_EQ(r.positions[0], 120);
  EXPECT_EQ(r.positions[1], 130);
  EXPECT_EQ(r.positions[2], 255);
  EXPECT_EQ(r.status.motion_status, 1);  // one or two fingers stopped early
  EXPECT_TRUE(sim.model().holding_object());
  EXPECT_GT(r.status.fingers[0].current, 0);  // pressing on the object

  // One finger on an object is not a hold.
  client.open();
  client.wait_until_stopped(kWait);
  sim.set_contacts({std::nullopt, std::nullopt, 90.0});
  client.close();
  const GripResult one = client.wait_until_stopped(kWait);
  EXPECT_FALSE(one.object_held);
  EXPECT_TRUE(one.stopped_on_object[2]);
  EXPECT_EQ(one.positions[2], 90);
}

TEST(RobotiqGripperClient, ChangesToPinchModeAndWaitsForIt) {
  SimGripper sim;
  RobotiqGripperClient client(sim.client_options());
  client.connect();
  client.activate(kWait);
  client.close();
  client.wait_until_stopped(kWait);
  client.set_mode(GraspMode::kPinch, kWait);
  EXPECT_EQ(sim.model().mode(), drawerbench::sim::GripperMode::kPinch);
  EXPECT_EQ(client.mode(), GraspMode::kPinch);
  const GripperStatus s = client.status();
  EXPECT_TRUE(s.ready());
  EXPECT_EQ(s.mode, GraspMode::kPinch);
  EXPECT_EQ(s.scissor.position, 220);  // the model's pinch position
  // The request (closed) is carried out after the mode change.
  EXPECT_EQ(s.fingers[0].position, 255);
  // Moves keep the mode.
  client.open();
  const GripResult r = client.wait_until_stopped(kWait);
  EXPECT_EQ(r.status.mode, GraspMode::kPinch);
  EXPECT_EQ(r.positions[0], 0);
  // A second client connecting to the running gripper takes over its state without a reset.
  RobotiqGripperClient other(sim.client_options());
  other.connect();
  EXPECT_EQ(other.mode(), GraspMode::kPinch);
  other.close();
  EXPECT_TRUE(other.wait_until_stopped(kWait).status.ready());
  EXPECT_EQ(sim.model().mode(), drawerbench::sim::GripperMode::kPinch);
}

TEST(RobotiqGripperClient, AMoveBeforeActivationSurfacesFault07) {
  SimGripper sim;
  RobotiqGripperClient client(sim.client_options());
  client.connect();
  client.close();
  try {
    client.wait_until_stopped(kWait);
    FAIL() << "a move without activation finished";
  } catch (const GripperError& e) {
    EXPECT_EQ(e.kind(), GripperError::Kind::kFault);
    EXPECT_EQ(e.fault(), 0x07);
    EXPECT_NE(std::string(e.what()).find("activation bit must be set"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(client.status().fault, 0x07);
  EXPECT_THROW(client.set_mode(GraspMode::kWide, kWait), GripperError);
  // Activation clears it.
  client.activate(kWait);
  EXPECT_EQ(client.status().fault, 0);
  client.close();
  EXPECT_EQ(client.wait_until_stopped(kWait).positions[0], 255);
}

TEST(RobotiqGripperClient, ActivationAfterAnAutomaticReleaseResetsFirst) {
  SimGripper sim;
  RobotiqGripperClient client(sim.client_options());
  client.connect();
  client.activate(kWait);
  // rATR set by someone else (e.g. the emergency release of a teach pendant program).
  const std::uint8_t atr = 0x01 | 0x10;
  sim.model().write_output_bytes(0, &atr, 1);
  for (int i = 0; i < 2000 && client.status().fault != 0x0F; ++i) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  ASSERT_EQ(client.status().fault, 0x0F);
  client.activate(kWait);
  EXPECT_TRUE(client.status().ready());
  EXPECT_EQ(client.status().fault, 0);
}

TEST(RobotiqGripperClient, RefusesOutOfRangeArgumentsNamingThem) {
  SimGripper sim;
  RobotiqGripperClient client(sim.client_options());
  client.connect();
  EXPECT_NE(message_of([&] { client.move(256, 0, 0); }).find("position 256 is outside 0..255"),
            std::string::npos);
  EXPECT_NE(message_of([&] { client.move(0, -1, 0); }).find("speed -1"), std::string::npos);
  EXPECT_NE(message_of([&] { client.move(0, 0, 300); }).find("force 300"), std::string::npos);
  EXPECT_THROW(client.move(0, 0, 300), std::invalid_argument);
  RobotiqGripperClientOptions bad = sim.client_options();
  bad.unit_id = 256;
  EXPECT_THROW(RobotiqGripperClient{bad}, std::invalid_argument);
  bad = sim.client_options();
  bad.response_timeout = milliseconds(0);
  EXPECT_THROW(RobotiqGripperClient{bad}, std::invalid_argument);
}

TEST(RobotiqGripperClient, CallsBeforeConnectFailClearly) {
  RobotiqGripperClient client(RobotiqGripperClientOptions{});
  try {
    client.status();
    FAIL();
  } catch (const GripperError& e) {
    EXPECT_EQ(e.kind(), GripperError::Kind::kNotConnected);
    EXPECT_NE(std::string(e.what()).find("call connect()"), std::string::npos);
  }
}

TEST(RobotiqGripperClient, ConnectionRefusedNamesTheEndpointAndTheFix) {
  RobotiqGripperClientOptions o;
  o.host = "127.0.0.1";
  o.port = drawerbench::test::unused_loopback_port();
  RobotiqGripperClient client(o);
  try {
    client.connect();
    FAIL() << "connected to a closed port";
  } catch (const GripperError& e) {
    EXPECT_EQ(e.kind(), GripperError::Kind::kConnect);
    const std::string m = e.what();
    EXPECT_NE(m.find("127.0.0.1:" + std::to_string(o.port)), std::string::npos) << m;
    EXPECT_NE(m.find("is the gripper powered"), std::string::npos) << m;
  }
  EXPECT_FALSE(client.connected());
}

TEST(RobotiqGripperClient, ASilentPeerTimesOutInsteadOfHanging) {
  SilentServer silent;
  RobotiqGripperClientOptions o;
  o.host = "127.0.0.1";
  o.port = silent.port();
  o.response_timeout = milliseconds(200);
  RobotiqGripperClient client(o);
  try {
    client.connect();  // the connect works; the first status read does not
    FAIL() << "a silent peer passed for a gripper";
  } catch (const GripperError& e) {
    EXPECT_EQ(e.kind(), GripperError::Kind::kTimeout);
    const std::string m = e.what();
    EXPECT_NE(m.find("no answer within 200 ms"), std::string::npos) << m;
    EXPECT_NE(m.find("unit id 2"), std::string::npos) << m;
  }
  EXPECT_FALSE(client.connected());
}

TEST(RobotiqGripperClient, ANonModbusPeerIsReportedAsSuch) {
  SilentServer http("HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n");
  RobotiqGripperClientOptions o;
  o.host = "127.0.0.1";
  o.port = http.port();
  o.response_timeout = milliseconds(500);
  RobotiqGripperClient client(o);
  const std::string m = message_of([&] { client.connect(); });
  EXPECT_NE(m.find("127.0.0.1:" + std::to_string(o.port)), std::string::npos) << m;
  EXPECT_TRUE(m.find("not a valid Modbus reply") != std::string::npos ||
              m.find("no answer within") != std::string::npos)
      << m;
  EXPECT_FALSE(client.connected());
}

TEST(RobotiqGripperClient, AWrongUnitIdIsNamed) {
  SimGripper sim;
  RobotiqGripperClientOptions o = sim.client_options();
  o.unit_id = 7;
  RobotiqGripperClient client(o);
  try {
    client.connect();
    FAIL() << "unit 7 answered";
  } catch (const GripperError& e) {
    EXPECT_EQ(e.kind(), GripperError::Kind::kProtocol);
    EXPECT_NE(std::string(e.what()).find("unit id 7"), std::string::npos) << e.what();
  }
}

TEST(RobotiqGripperClient, AWaitThatCannotFinishTimesOutWithWhatItSaw) {
  SimGripper sim;
  RobotiqGripperClient client(sim.client_options());
  client.connect();
  client.activate(kWait);
  client.close(0, 0);  // slowest speed: 255 counts at 200 counts/s take over a second
  try {
    client.wait_until_stopped(milliseconds(50));
    FAIL() << "a full close finished within 50 ms";
  } catch (const GripperError& e) {
    EXPECT_EQ(e.kind(), GripperError::Kind::kTimeout);
    EXPECT_NE(std::string(e.what()).find("last status: gACT 1"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(client.connected());  // a wait timing out is no transport error
  EXPECT_EQ(client.wait_until_stopped(kWait).positions[0], 255);
}
