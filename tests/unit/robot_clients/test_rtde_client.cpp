// The RTDE client against the simulated controller on loopback, and against misbehaving peers.
#include <gtest/gtest.h>

#include "tests/support/fake_peer.hpp"
#include "tests/support/loopback.hpp"

#include <chrono>
#include <functional>
#include <memory>
#include <thread>

#include "core/kinematics/robot_model.hpp"
#include "core/robot/rtde_client.hpp"
#include "core/robot/rtde_force_source.hpp"
#include "core/sim/rtde_server.hpp"
#include "core/sim/sim_controller.hpp"

using namespace drawerbench;
using namespace drawerbench::robot;
using drawerbench::test::eventually;
using drawerbench::test::FakePeer;
using namespace std::chrono_literals;

namespace {

struct SimRobot {
  explicit SimRobot(const char* robot, sim::RtdeServerOptions o = {})
      : controller(kinematics::builtin_robot_model(robot)) {
    o.port = 0;
    server = std::make_unique<sim::RtdeServer>(controller, o);
    controller.start_realtime();
  }
  ~SimRobot() {
    if (server) server->stop();
    controller.stop_realtime();
  }
  std::uint16_t port() const { return server->port(); }
  sim::SimController controller;
  std::unique_ptr<sim::RtdeServer> server;
};

RtdeClientOptions options_for(std::uint16_t port) {
  RtdeClientOptions o;
  o.port = port;
  o.connect_timeout = 2000ms;
  o.reply_timeout = 2000ms;
  return o;
}

std::vector<std::uint8_t> rtde_packet(rtde::PacketType t, const rtde::Writer& w) {
  return rtde::encode(t, w.bytes());
}

// A scripted e-Series RTDE peer for one connection: answers the handshake, one output recipe of a
// single DOUBLE, start and pause; after its start reply it calls after_start(fd).
void serve_scripted_rtde(int fd, const std::atomic<bool>& stopping,
                         const std::function<void(int)>& after_start) {
  rtde::PacketFramer framer;
  while (!stopping) {
    bool closed = false;
    const auto bytes = FakePeer::receive(fd, 20, &closed);
    if (closed) return;
    if (bytes.empty()) continue;
    framer.append(bytes.data(), bytes.size());
    while (auto p = framer.next()) {
      rtde::Writer w;
      switch (p->type) {
        case rtde::PacketType::kRequestProtocolVersion:
        case rtde::PacketType::kStart:
        case rtde::PacketType::kPause:
          w.u8(1);
          break;
        case rtde::PacketType::kGetUrControlVersion:
          for (std::uint32_t v : {5u, 11u, 0u, 1u}) w.u32(v);
          break;
        case rtde::PacketType::kSetupOutputs:
          w.u8(1);
          w.text("DOUBLE");
          break;
        default:
          continue;
      }
      FakePeer::send_all(fd, rtde_packet(p->type, w));
      if (p->type == rtde::PacketType::kStart) after_start(fd);
    }
  }
}

}  // namespace

TEST(RtdeClient, StreamsEveryPackageAt500HzFromAnESeriesController) {
  SimRobot robot("ur5e");
  RtdeClient client(options_for(robot.port()));
  client.connect();
  EXPECT_EQ(client.protocol_version(), 2);
  EXPECT_EQ(client.controller_version().major, 5u);
  EXPECT_TRUE(client.controller_version().has_external_registers());
  EXPECT_DOUBLE_EQ(client.default_frequency_hz(), 500.0);
  const OutputRecipe recipe =
      client.setup_outputs({"timestamp", "actual_q", "actual_TCP_pose", "robot_mode", "safety_mode",
                            "runtime_state", "speed_scaling", "actual_digital_input_bits"});
  EXPECT_DOUBLE_EQ(recipe.rate_hz, 500.0);
  ASSERT_EQ(recipe.types.size(), 8u);
  EXPECT_EQ(recipe.types[1], rtde::DataType::kVector6d);
  EXPECT_EQ(recipe.types[3], rtde::DataType::kInt32);
  client.start();
  std::vector<DataPackage> got;
  while (got.size() < 250) {
    auto p = client.wait_next(2000ms);
    ASSERT_TRUE(p.has_value()) << client.stats().last_error;
    got.push_back(std::move(*p));
  }
  for (std::size_t i = 1; i < got.size(); ++i) {
    EXPECT_NEAR(
        got[i].get<double>(recipe, "timestamp") - got[i - 1].get<double>(recipe, "timestamp"),
        0.002, 1e-9);
  }
  EXPECT_EQ(got.back().get<std::int32_t>(recipe, "robot_mode"), 7);  // RUNNING
  const auto q = got.back().get<std::array<double, 6>>(recipe, "actual_q");
  EXPECT_NEAR(q[1], -1.5708, 1e-9);
  client.pause();
  EXPECT_FALSE(client.started());
  const RtdeClientStats s = client.stats();
  EXPECT_EQ(s.controller_gaps, 0u);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.malformed, 0u);
  EXPECT_GE(s.packages, 250u);
  EXPECT_GT(s.reader_cpu_s, 0.0);
  EXPECT_THROW((void)recipe.index_of("actual_qd"), std::out_of_range);
  client.disconnect();
  EXPECT_FALSE(client.connected());
}

TEST(RtdeClient, CbSeriesDefaultsTo125HzAndRoundsTheRateLikeTheController) {
  SimRobot robot("ur5");
  RtdeClient client(options_for(robot.port()));
  client.connect();
  EXPECT_EQ(client.controller_version().major, 3u);
  EXPECT_DOUBLE_EQ(client.default_frequency_hz(), 125.0);
  EXPECT_THROW(client.setup_outputs({"timestamp"}, 500.0), std::invalid_argument);
  const OutputRecipe slow = client.setup_outputs({"timestamp"}, 50.0);
  EXPECT_DOUBLE_EQ(slow.rate_hz, 62.5);  // 125 / floor(125 / 50)
  const OutputRecipe fast = client.setup_outputs({"timestamp", "actual_TCP_force"});
  EXPECT_DOUBLE_EQ(fast.rate_hz, 125.0);
  EXPECT_NE(slow.id, fast.id);
  client.start();
  int slow_count = 0, fast_count = 0;
  double last_slow = -1.0;
  while (slow_count < 10) {
    auto p = client.wait_next(2000ms);
    ASSERT_TRUE(p.has_value());
    if (p->recipe == slow.id) {
      const double t = p->get<double>(slow, "timestamp");
      if (last_slow >= 0.0) {
        EXPECT_NEAR(t - last_slow, 0.016, 1e-9);
      }
      last_slow = t;
      ++slow_count;
    } else {
      EXPECT_EQ(p->recipe, fast.id);
      ++fast_count;
    }
  }
  EXPECT_GE(fast_count, 15);
  EXPECT_EQ(client.stats().controller_gaps, 0u);
}

TEST(RtdeClient, ProtocolVersionOneWorksToo) {
  SimRobot robot("ur5");
  RtdeClientOptions o = options_for(robot.port());
  o.max_protocol_version = 1;
  RtdeClient client(o);
  client.connect();
  EXPECT_EQ(client.protocol_version(), 1);
  const OutputRecipe r = client.setup_outputs({"timestamp", "actual_q"});
  client.start();
  auto p = client.wait_next(2000ms);
  ASSERT_TRUE(p.has_value()) << client.stats().last_error;
  EXPECT_EQ(p->recipe, r.id);
  EXPECT_EQ(p->values.size(), 2u);
}

TEST(RtdeClient, FallsBackToVersionOneWhenTwoIsRefused) {
  // A controller that only knows v1 (CB3 before 3.3 knew no RTDE; early 3.x had only v1).
  FakePeer peer([](int fd, const std::atomic<bool>& stopping) {
    rtde::PacketFramer framer;
    while (!stopping) {
      bool closed = false;
      const auto bytes = FakePeer::receive(fd, 20, &closed);
      if (closed) return;
      if (bytes.empty()) continue;
      framer.append(bytes.data(), bytes.size());
      while (auto p = framer.next()) {
        rtde::Writer w;
        if (p->type == rtde::PacketType::kRequestProtocolVersion) {
          rtde::Reader r(p->payload);
          w.u8(r.u16() == 1 ? 1 : 0);
        } else if (p->type == rtde::PacketType::kGetUrControlVersion) {
          for (std::uint32_t v : {3u, 2u, 0u, 1234u}) w.u32(v);
        } else {
          return;
        }
        FakePeer::send_all(fd, rtde_packet(p->type, w));
      }
    }
  });
  RtdeClient client(options_for(peer.port()));
  client.connect();
  EXPECT_EQ(client.protocol_version(), 1);
  EXPECT_EQ(client.controller_version().text(), "3.2.0.1234");
  EXPECT_FALSE(client.controller_version().has_external_registers());
}

TEST(RtdeClient, UnknownNamesAreNotFoundErrorsThatNameThem) {
  SimRobot robot("ur5");
  RtdeClient client(options_for(robot.port()));
  client.connect();
  try {
    client.setup_outputs({"actual_q", "actual_tcp_pose", "ft_raw_wrench"});
    FAIL() << "expected NOT_FOUND";
  } catch (const RtdeError& e) {
    EXPECT_EQ(e.kind(), RtdeError::Kind::kNotFound);
    const std::string m = e.what();
    EXPECT_NE(m.find("actual_tcp_pose (NOT_FOUND)"), std::string::npos) << m;
    EXPECT_NE(m.find("ft_raw_wrench"), std::string::npos) << m;  // e-Series only
    EXPECT_EQ(m.find("actual_q,"), std::string::npos) << m;
  }
  try {
    client.setup_inputs({"input_int_register_24", "input_bogus"});
    FAIL() << "expected NOT_FOUND";
  } catch (const RtdeError& e) {
    EXPECT_EQ(e.kind(), RtdeError::Kind::kNotFound);
    EXPECT_NE(std::string(e.what()).find("input_bogus"), std::string::npos);
  }
  EXPECT_THROW(client.start(), RtdeError);  // nothing usable was set up
}

TEST(RtdeClient, InputsReachUrScriptAndAreExclusivePerClient) {
  sim::RtdeServerOptions o;
  o.fieldbus_owns_registers_0_to_23 = true;
  SimRobot robot("ur5e", o);
  RtdeClient a(options_for(robot.port()));
  a.connect();
  const InputRecipe in = a.setup_inputs({"input_int_register_24", "input_double_register_24"});
  ASSERT_EQ(in.types.size(), 2u);
  EXPECT_EQ(in.types[0], rtde::DataType::kInt32);
  const OutputRecipe out =
      a.setup_outputs({"output_int_register_24", "output_double_register_24"}, 125.0);
  a.start();
  ASSERT_TRUE(robot.controller.send_program(
      "def echo():\n"
      "  while True:\n"
      "    write_output_integer_register(24, read_input_integer_register(24) + 1)\n"
      "    write_output_float_register(24, 2 * read_input_float_register(24))\n"
      "    sync()\n"
      "  end\n"
      "end\n"));
  a.send(in, {std::int32_t{41}, 1.25});
  EXPECT_TRUE(eventually([&] {
    const auto p = a.latest();
    return p && p->get<std::int32_t>(out, "output_int_register_24") == 42 &&
           p->get<double>(out, "output_double_register_24") == 2.5;
  })) << a.stats().last_error;
  EXPECT_THROW(a.send(in, {std::int32_t{1}}), std::invalid_argument);  // count
  EXPECT_THROW(a.send(in, {1.0, 1.0}), std::invalid_argument);         // type
  // A second client cannot take the same input; registers 0-23 belong to the fieldbus here.
  RtdeClient b(options_for(robot.port()));
  b.connect();
  try {
    b.setup_inputs({"input_int_register_24"});
    FAIL() << "expected IN_USE";
  } catch (const RtdeError& e) {
    EXPECT_EQ(e.kind(), RtdeError::Kind::kInUse);
    EXPECT_NE(std::string(e.what()).find("input_int_register_24"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("24-47"), std::string::npos);
  }
  EXPECT_THROW(b.setup_inputs({"input_int_register_3"}), RtdeError);
  EXPECT_NO_THROW(b.setup_inputs({"input_int_register_25"}));
}

TEST(RtdeClient, ASlowConsumerLosesTheOldestPackagesAndIsToldHowMany) {
  SimRobot robot("ur5e");
  RtdeClientOptions o = options_for(robot.port());
  o.buffer_capacity = 20;
  RtdeClient client(o);
  client.connect();
  client.setup_outputs({"timestamp"});
  client.start();
  ASSERT_TRUE(eventually([&] { return client.stats().dropped > 50; }));
  const auto kept = client.take_all();
  const RtdeClientStats s = client.stats();
  EXPECT_LE(kept.size(), 20u);
  EXPECT_GE(kept.size(), 1u);
  EXPECT_EQ(s.controller_gaps, 0u);  // the reader itself lost nothing
  // What is kept is the newest, in order.
  for (std::size_t i = 1; i < kept.size(); ++i) {
    EXPECT_GT(kept[i].host_time_s, kept[i - 1].host_time_s - 1e-6);
  }
}

TEST(RtdeClient, ReconnectsWithAFullHandshakeAfterTheControllerGoesAway) {
  SimRobot robot("ur5e");
  const std::uint16_t port = robot.port();
  RtdeClientOptions o = options_for(port);
  o.auto_reconnect = true;
  o.reconnect_period = 50ms;
  RtdeClient client(o);
  client.connect();
  const OutputRecipe out = client.setup_outputs({"timestamp", "actual_q"}, 125.0);
  const InputRecipe in = client.setup_inputs({"input_int_register_30"});
  client.start();
  ASSERT_TRUE(client.wait_next(2000ms).has_value());
  robot.server->stop();  // the controller is killed mid-stream
  ASSERT_TRUE(eventually([&] { return !client.connected(); }));
  EXPECT_NE(client.stats().last_error.find("127.0.0.1:" + std::to_string(port)), std::string::npos)
      << client.stats().last_error;
  // A new controller process on the same port: the client redoes the handshake by itself.
  sim::RtdeServerOptions so;
  so.port = port;
  robot.server = std::make_unique<sim::RtdeServer>(robot.controller, so);
  ASSERT_TRUE(eventually([&] { return client.connected(); }, 10000ms)) << client.stats().last_error;
  client.take_all();
  auto p = client.wait_next(3000ms);
  ASSERT_TRUE(p.has_value()) << client.stats().last_error;
  EXPECT_EQ(p->recipe, out.id);
  EXPECT_EQ(client.stats().reconnects, 1u);
  EXPECT_TRUE(client.started());
  EXPECT_NO_THROW(client.send(in, {std::int32_t{7}}));  // the input recipe came back too
}

TEST(RtdeClient, WithoutReconnectALostControllerIsReportedAndNothingHangs) {
  SimRobot robot("ur5e");
  RtdeClient client(options_for(robot.port()));
  client.connect();
  client.setup_outputs({"timestamp"});
  client.start();
  ASSERT_TRUE(client.wait_next(2000ms).has_value());
  robot.server->stop();
  ASSERT_TRUE(eventually([&] { return !client.connected(); }));
  client.take_all();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(client.wait_next(200ms).has_value());
  EXPECT_THROW(client.pause(), std::exception);
  client.disconnect();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);  // bounded, not a timing assertion
}

TEST(RtdeClient, RefusedAndSilentPeersGiveClearErrors) {
  const std::uint16_t closed_port = drawerbench::test::unused_loopback_port();
  RtdeClient refused(options_for(closed_port));
  try {
    refused.connect();
    FAIL() << "expected a connection error";
  } catch (const ConnectionError& e) {
    EXPECT_EQ(e.kind(), ConnectionError::Kind::kConnect);
    EXPECT_NE(std::string(e.what()).find(std::to_string(closed_port)), std::string::npos);
  }
  FakePeer silent([](int, const std::atomic<bool>& stopping) { FakePeer::idle(stopping); });
  RtdeClientOptions o = options_for(silent.port());
  o.reply_timeout = 300ms;
  RtdeClient client(o);
  try {
    client.connect();
    FAIL() << "expected a timeout";
  } catch (const ConnectionError& e) {
    EXPECT_EQ(e.kind(), ConnectionError::Kind::kTimeout);
    EXPECT_NE(std::string(e.what()).find("request protocol version"), std::string::npos)
        << e.what();
  }
}

TEST(RtdeClient, GarbageTextMessagesAndStallsAreSurfaced) {
  // A peer that handshakes, accepts a recipe and start, sends one text message, then either
  // stays silent (a stall) or sends bytes that are not RTDE.
  std::atomic<int> mode{0};
  FakePeer peer([&](int fd, const std::atomic<bool>& stopping) {
    serve_scripted_rtde(fd, stopping, [&](int) {
      rtde::Writer m;
      const std::string text = "Recipe uses deprecated variable", source = "RTDE";
      m.u8(static_cast<std::uint8_t>(text.size()));
      m.text(text);
      m.u8(static_cast<std::uint8_t>(source.size()));
      m.text(source);
      m.u8(2);
      FakePeer::send_all(fd, rtde_packet(rtde::PacketType::kTextMessage, m));
      rtde::Writer d;  // one good package, one with a wrong recipe id
      d.u8(1);
      d.f64(1.0);
      FakePeer::send_all(fd, rtde_packet(rtde::PacketType::kDataPackage, d));
      rtde::Writer bad;
      bad.u8(9);
      bad.f64(2.0);
      FakePeer::send_all(fd, rtde_packet(rtde::PacketType::kDataPackage, bad));
      if (mode == 1) FakePeer::send_all(fd, {0x00, 0x01, 0xff, 0xfe, 0x00});
    });
  });
  for (int m : {0, 1}) {
    mode = m;
    RtdeClientOptions o = options_for(peer.port());
    o.stall_timeout = 200ms;
    RtdeClient client(o);
    client.connect();
    client.setup_outputs({"timestamp"});
    client.start();
    auto p = client.wait_next(2000ms);
    ASSERT_TRUE(p.has_value());
    EXPECT_DOUBLE_EQ(std::get<double>(p->values[0]), 1.0);
    ASSERT_TRUE(eventually([&] { return client.stats().malformed >= 1; }));
    const auto messages = client.take_messages();
    ASSERT_EQ(messages.size(), 1u);
    EXPECT_EQ(messages[0].text, "Recipe uses deprecated variable");
    EXPECT_EQ(messages[0].level_name(), "warning");
    if (m == 0) {
      ASSERT_TRUE(eventually([&] { return client.stats().stalls >= 1; }));
      EXPECT_NE(client.stats().last_error.find("no data package"), std::string::npos);
      EXPECT_TRUE(client.connected());
    } else {
      ASSERT_TRUE(eventually([&] { return !client.connected(); }));
      EXPECT_NE(client.stats().last_error.find("not RTDE"), std::string::npos)
          << client.stats().last_error;
    }
    client.disconnect();
  }
}

TEST(RtdeForceSource, GivesTheControllersTcpWrenchWithPoseAndTimestamp) {
  SimRobot robot("ur5e");
  RtdeForceSource source(options_for(robot.port()));
  EXPECT_EQ(source.frame(), WrenchFrame::kBase);
  EXPECT_NE(source.name().find("actual_TCP_force at 127.0.0.1:"), std::string::npos);
  ForceSource& as_interface = source;  // used through the common interface
  as_interface.start();
  EXPECT_DOUBLE_EQ(source.rate_hz(), 500.0);
  const auto first = as_interface.wait_next(2000ms);
  ASSERT_TRUE(first.has_value());
  ASSERT_TRUE(first->tcp_pose.has_value());
  EXPECT_GT(first->host_time_s, 1.7e9);  // Unix time
  std::this_thread::sleep_for(100ms);
  const auto batch = as_interface.take();
  ASSERT_GE(batch.size(), 10u);
  for (std::size_t i = 1; i < batch.size(); ++i) {
    EXPECT_NEAR(batch[i].source_time_s - batch[i - 1].source_time_s, 0.002, 1e-9);
  }
  const ForceSourceStats s = as_interface.stats();
  EXPECT_TRUE(s.connected);
  EXPECT_EQ(s.dropped, 0u);
  as_interface.stop();
  EXPECT_FALSE(as_interface.wait_next(50ms).has_value());
}

TEST(RtdeClient, CountsPackagesTheControllerDropped) {
  // A controller under load skips packages and sends the newest: the timestamps jump.
  FakePeer peer([](int fd, const std::atomic<bool>& stopping) {
    serve_scripted_rtde(fd, stopping, [](int conn) {
      // 10 cycles at 500 Hz with cycles 3, 4 and 7 missing: 3 lost packages.
      for (int cycle = 0; cycle < 10; ++cycle) {
        if (cycle == 3 || cycle == 4 || cycle == 7) continue;
        rtde::Writer d;
        d.u8(1);
        d.f64(100.0 + 0.002 * cycle);
        FakePeer::send_all(conn, rtde_packet(rtde::PacketType::kDataPackage, d));
      }
    });
  });
  RtdeClient client(options_for(peer.port()));
  client.connect();
  client.setup_outputs({"timestamp"});
  client.start();
  ASSERT_TRUE(eventually([&] { return client.stats().packages == 7; }));
  EXPECT_EQ(client.stats().controller_gaps, 3u);
  EXPECT_EQ(client.stats().dropped, 0u);
}
