// The primary/secondary interface client against the simulated controller, hand-built messages
// of several controller versions, the public URSim fixture, and a mutation fuzz of the parser.
#include <gtest/gtest.h>

#include "tests/support/fake_peer.hpp"
#include "tests/support/hex.hpp"
#include "tests/support/loopback.hpp"

#include <chrono>
#include <fstream>
#include <random>
#include <sstream>

#include "core/kinematics/robot_model.hpp"
#include "core/robot/primary_client.hpp"
#include "core/sim/primary_server.hpp"
#include "core/sim/sim_controller.hpp"

using namespace drawerbench;
using namespace drawerbench::robot;
using drawerbench::test::eventually;
using drawerbench::test::FakePeer;
using namespace std::chrono_literals;

namespace {

struct SimRobot {
  explicit SimRobot(const char* robot) : controller(kinematics::builtin_robot_model(robot)) {
    sim::PrimaryServerOptions o;
    o.primary_port = 0;
    o.secondary_port = 0;
    o.realtime_port = 0;
    server = std::make_unique<sim::PrimaryServer>(controller, o);
    controller.start_realtime();
  }
  ~SimRobot() {
    server->stop();
    controller.stop_realtime();
  }
  sim::SimController controller;
  std::unique_ptr<sim::PrimaryServer> server;
};

PrimaryClientOptions options_for(std::uint16_t port) {
  PrimaryClientOptions o;
  o.port = port;
  return o;
}

std::vector<std::uint8_t> fixture(const std::string& name) {
  std::ifstream in(std::string(DRAWERBENCH_SOURCE_DIR) + "/tests/fixtures/" + name);
  std::stringstream text;
  text << in.rdbuf();
  std::string hex;
  for (char c : text.str()) {
    if (std::isxdigit(static_cast<unsigned char>(c))) hex += c;
  }
  return drawerbench::test::from_hex(hex);
}

// A message: int32 size + type + body.
std::vector<std::uint8_t> message(std::uint8_t type, const std::vector<std::uint8_t>& body) {
  rtde::Writer w;
  w.u32(static_cast<std::uint32_t>(body.size() + 5));
  w.u8(type);
  std::vector<std::uint8_t> out = w.bytes();
  out.insert(out.end(), body.begin(), body.end());
  return out;
}

// Robot mode data as controller version `size` lays it out (38: 3.0, 46: 3.2, 47: 3.5+/5.x).
std::vector<std::uint8_t> robot_mode_subpackage(std::size_t size, bool program_running) {
  rtde::Writer w;
  w.u32(static_cast<std::uint32_t>(size));
  w.u8(0);
  w.u64(123456);
  for (bool b : {true, true, true, false, false, program_running, false}) w.u8(b ? 1 : 0);
  w.u8(7);  // RUNNING
  w.u8(0);
  w.f64(0.5);   // target speed fraction
  w.f64(0.25);  // speed scaling (3.0+)
  if (size >= 46) w.f64(0.75);
  if (size >= 47) w.u8(0);
  EXPECT_EQ(w.bytes().size(), size);
  return w.bytes();
}

std::vector<std::uint8_t> version_message() {
  return primary::encode_version_message(1, "URControl", 3, 15, 7, 106331, "10-11-2023");
}

}  // namespace

TEST(ProgramLayout, IsCheckedLikeTheController) {
  EXPECT_EQ(check_program_layout("def open_drawer():\n  sync()\nend\n"), "open_drawer");
  EXPECT_EQ(check_program_layout("\nsec watch():\n  x = 1\nend\n\n"), "watch");
  EXPECT_THROW(check_program_layout("def a():\n  sync()\nend"), std::invalid_argument);
  EXPECT_THROW(check_program_layout("  def a():\n  sync()\nend\n"), std::invalid_argument);
  try {
    check_program_layout("def a():\n  sync()\n  end\n");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

TEST(PrimaryClient, ReadsVersionAndRobotStateFromTheController) {
  SimRobot robot("ur5e");
  PrimaryClient client(options_for(robot.server->primary_port()));
  client.connect();
  ASSERT_TRUE(client.version().has_value());
  EXPECT_EQ(client.version()->text, "URControl");
  EXPECT_EQ(client.version()->major, 5);
  const auto s = client.wait_state(2000ms);
  ASSERT_TRUE(s.has_value());
  ASSERT_TRUE(s->state.mode && s->state.joints && s->state.cartesian && s->state.kinematics);
  EXPECT_EQ(s->state.mode->robot_mode, 7);
  EXPECT_NEAR(s->state.joints->q_actual[1], -1.5708, 1e-9);
  EXPECT_NEAR(s->state.kinematics->a[1], -0.425, 1e-9);
  EXPECT_EQ(client.stats().malformed, 0u);
}

TEST(PrimaryClient, RunsAProgramAndKnowsWhenItStartedAndStopped) {
  SimRobot robot("ur5");
  PrimaryClient client(options_for(robot.server->primary_port()));
  client.connect();
  const ProgramRun run = client.run_program(
      "def hello():\n  textmsg(\"hello from the robot\")\n  sleep(0.1)\nend\n", 2000ms, 5000ms);
  EXPECT_TRUE(run.ok()) << run.summary();
  EXPECT_EQ(run.name, "hello");
  ASSERT_EQ(run.texts.size(), 1u);
  EXPECT_EQ(run.texts[0], "hello from the robot");
  EXPECT_GT(run.duration_s, 0.05);
}

TEST(PrimaryClient, ReportsCompileAndRuntimeErrorsWithLineAndColumn) {
  SimRobot robot("ur5");
  PrimaryClient client(options_for(robot.server->primary_port()));
  client.connect();
  const ProgramRun bad =
      client.run_program("def bad():\n  movej(tool_pose())\nend\n", 2000ms, 5000ms);
  EXPECT_FALSE(bad.started);
  ASSERT_EQ(bad.exceptions.size(), 1u) << bad.summary();
  EXPECT_EQ(bad.exceptions[0].line, 2);
  EXPECT_NE(bad.exceptions[0].text.find("compile_error_name_not_found"), std::string::npos);
  EXPECT_NE(bad.summary().find("rejected"), std::string::npos);

  const ProgramRun crash =
      client.run_program("def crash():\n  l = [1, 2]\n  x = l[5]\nend\n", 2000ms, 5000ms);
  EXPECT_TRUE(crash.started) << crash.summary();
  EXPECT_TRUE(crash.stopped) << crash.summary();
  ASSERT_FALSE(crash.exceptions.empty()) << crash.summary();
  EXPECT_EQ(crash.exceptions[0].line, 3);
  EXPECT_FALSE(crash.ok());
}

TEST(PrimaryClient, AProgramThatDoesNotEndTimesOutAndANewOneReplacesIt) {
  SimRobot robot("ur5e");
  PrimaryClient client(options_for(robot.server->primary_port()));
  client.connect();
  const ProgramRun spin =
      client.run_program("def spin():\n  while True:\n    sync()\n  end\nend\n", 2000ms, 300ms);
  EXPECT_TRUE(spin.started);
  EXPECT_FALSE(spin.stopped);
  EXPECT_TRUE(spin.timed_out);
  const ProgramRun quick = client.run_program("def quick():\n  sync()\nend\n", 2000ms, 3000ms);
  EXPECT_TRUE(quick.ok()) << quick.summary();
}

TEST(PrimaryClient, ParsesEveryRobotModeDataLayoutAndSkipsWhatItDoesNotKnow) {
  // The peer sends the next state only when the client asks (any line), so none is missed.
  FakePeer peer([](int fd, const std::atomic<bool>& stopping) {
    FakePeer::send_all(fd, version_message());
    const auto wait_for_request = [&] {
      bool closed = false;
      while (!stopping && !closed && FakePeer::receive(fd, 20, &closed).empty()) {
      }
    };
    for (std::size_t size : {38u, 46u, 47u}) {
      wait_for_request();
      std::vector<std::uint8_t> body = robot_mode_subpackage(size, size == 47);
      // An unknown sub-package (type 99, 9 bytes) between known ones: skipped by length.
      for (std::uint8_t b : {0, 0, 0, 9, 99, 1, 2, 3, 4}) body.push_back(b);
      FakePeer::send_all(fd, message(25, {1, 2, 3}));  // program state message: skipped
      FakePeer::send_all(fd, message(16, body));
    }
    wait_for_request();
    FakePeer::send_all(fd, message(20, {0, 1}));  // a robot message cut short: malformed
    FakePeer::send_all(fd, fixture("urcl_robot_state.hex"));
    FakePeer::idle(stopping);
  });
  PrimaryClient client(options_for(peer.port()));
  client.connect();
  EXPECT_EQ(client.version()->minor, 15);
  std::vector<RobotStateSample> states;
  while (states.size() < 4) {
    const std::uint64_t before = client.stats().robot_states;
    client.send_script("next\n");
    ASSERT_TRUE(eventually([&] { return client.stats().robot_states > before; }))
        << client.stats().last_error;
    states.push_back(*client.latest_state());
  }
  EXPECT_DOUBLE_EQ(states[0].state.mode->speed_scaling, 0.25);
  EXPECT_FALSE(states[0].state.mode->program_running);
  EXPECT_DOUBLE_EQ(states[1].state.mode->target_speed_fraction_limit, 0.75);
  EXPECT_TRUE(states[2].state.mode->program_running);
  EXPECT_EQ(states[2].state.unknown_subpackages, std::vector<std::uint8_t>{99});
  // The URSim 5.8 capture (UR5e): its calibrated DH.
  ASSERT_TRUE(states[3].state.kinematics.has_value());
  EXPECT_NEAR(states[3].state.kinematics->a[2], -0.3922, 1e-4);
  EXPECT_NEAR(states[3].state.kinematics->d[0], 0.1625, 1e-4);
  ASSERT_TRUE(eventually([&] { return client.stats().malformed == 1; }));
  const PrimaryClientStats s = client.stats();
  EXPECT_EQ(s.other_messages, 3u);
  EXPECT_GE(s.unknown_subpackages, 3u);
  EXPECT_TRUE(client.connected());  // one bad message does not end the session
}

TEST(PrimaryClient, SilentPeersGarbageAndLostConnectionsAreReported) {
  FakePeer silent([](int, const std::atomic<bool>& stopping) { FakePeer::idle(stopping); });
  PrimaryClientOptions o = options_for(silent.port());
  o.version_timeout = 300ms;
  PrimaryClient quiet(o);
  try {
    quiet.connect();
    FAIL() << "expected no version message";
  } catch (const ConnectionError& e) {
    EXPECT_EQ(e.kind(), ConnectionError::Kind::kProtocol);
    EXPECT_NE(std::string(e.what()).find("no version message"), std::string::npos);
  }
  EXPECT_FALSE(quiet.connected());

  // Version, then a size field that cannot be a message: out of step, reported, no hang.
  FakePeer garbage([](int fd, const std::atomic<bool>& stopping) {
    FakePeer::send_all(fd, version_message());
    FakePeer::send_all(fd, {0x7f, 0xff, 0xff, 0xff, 16, 1, 2, 3});
    FakePeer::idle(stopping);
  });
  PrimaryClient g(options_for(garbage.port()));
  g.connect();
  ASSERT_TRUE(eventually([&] { return !g.connected(); }));
  EXPECT_NE(g.stats().last_error.find("out of step"), std::string::npos) << g.stats().last_error;
  EXPECT_THROW(g.send_script("def a():\n  sync()\nend\n"), ConnectionError);

  // The controller goes away while a program runs: the run ends with connection_lost.
  auto robot = std::make_unique<SimRobot>("ur5");
  PrimaryClient c(options_for(robot->server->primary_port()));
  c.connect();
  std::thread killer([&] {
    std::this_thread::sleep_for(300ms);
    robot->server->stop();
  });
  const ProgramRun run = c.run_program("def long():\n  sleep(30)\nend\n", 2000ms, 20000ms);
  killer.join();
  EXPECT_TRUE(run.connection_lost) << run.summary();
  EXPECT_FALSE(c.connected());
}

TEST(PrimaryClient, ReconnectsWhenAskedTo) {
  auto robot = std::make_unique<SimRobot>("ur5");
  const std::uint16_t port = robot->server->primary_port();
  PrimaryClientOptions o = options_for(port);
  o.auto_reconnect = true;
  o.reconnect_period = 50ms;
  PrimaryClient c(o);
  c.connect();
  robot->server->stop();
  ASSERT_TRUE(eventually([&] { return !c.connected(); }));
  sim::PrimaryServerOptions so;
  so.primary_port = port;
  so.secondary_port = 0;
  so.realtime_port = 0;
  robot->server = std::make_unique<sim::PrimaryServer>(robot->controller, so);
  ASSERT_TRUE(eventually([&] { return c.connected(); }, 10000ms)) << c.stats().last_error;
  EXPECT_EQ(c.stats().reconnects, 1u);
  ASSERT_TRUE(c.wait_state(2000ms).has_value());
  const ProgramRun run = c.run_program("def again():\n  sync()\nend\n", 2000ms, 3000ms);
  EXPECT_TRUE(run.ok()) << run.summary();
}

// Mutations of the real URSim capture and of our own messages: the parser may refuse them
// (rtde::ProtocolError) but must never crash, read out of bounds (ASan builds check) or throw
// anything else. The libFuzzer target fuzz_primary (DRAWERBENCH_FUZZ) does the same, longer.
TEST(PrimaryParser, SurvivesMutatedInput) {
  std::vector<std::vector<std::uint8_t>> seeds = {
      fixture("urcl_robot_state.hex"), fixture("urcl_version_message.hex"),
      fixture("urcl_key_message.hex"), fixture("urcl_runtime_exception_message.hex"),
      message(16, robot_mode_subpackage(38, true))};
  std::mt19937 rng(12345);
  std::size_t refused = 0, parsed = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<std::uint8_t> bytes = seeds[static_cast<std::size_t>(i) % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits && !bytes.empty(); ++k) {
      const std::size_t at = rng() % bytes.size();
      switch (rng() % 4) {
        case 0:
          bytes[at] = static_cast<std::uint8_t>(rng());
          break;
        case 1:
          bytes.resize(at);
          break;
        case 2:
          bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                       static_cast<std::uint8_t>(rng()));
          break;
        default:
          bytes[at] ^= static_cast<std::uint8_t>(1U << (rng() % 8));
          break;
      }
    }
    primary::MessageFramer framer;
    framer.append(bytes.data(), bytes.size());
    try {
      while (auto m = framer.next()) {
        if (m->type == primary::MessageType::kRobotState) {
          (void)primary::decode_robot_state(m->body);
        } else if (m->type == primary::MessageType::kRobotMessage) {
          (void)primary::decode_robot_message(m->body);
        }
        ++parsed;
      }
    } catch (const rtde::ProtocolError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 1000u);  // the mutations really hit the checks
  EXPECT_GT(parsed, 1000u);   // and many still parse
}
