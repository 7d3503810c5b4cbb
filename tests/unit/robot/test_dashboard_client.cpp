#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>

#include "core/robot/dashboard_client.hpp"
#include "core/sim/dashboard_server.hpp"
#include "core/sim/sim_controller.hpp"

using namespace drawerbench;
using robot::ConnectionError;
using robot::DashboardClient;
using robot::DashboardError;
using robot::DashboardOptions;
using robot::Millis;
using RobotMode = DashboardClient::RobotMode;
using SafetyMode = DashboardClient::SafetyMode;
using ProgramState = DashboardClient::ProgramState;

namespace {

// Short reply timeouts so that the tests of dead peers finish quickly; the simulator answers
// within microseconds, so they are still generous for it.
DashboardOptions quick() {
  DashboardOptions o;
  o.connect_timeout = Millis(2000);
  o.reply_timeout = Millis(2000);
  o.poll_interval = Millis(20);
  return o;
}

sim::ControllerOptions powered_off() {
  sim::ControllerOptions o;
  o.initial_robot_mode = sim::RobotMode::kPowerOff;
  return o;
}

// A throwaway program folder for `load`.
struct ProgramDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("drawerbench_dashboard_client_" + std::to_string(::getpid()));
  ProgramDir() {
    std::filesystem::create_directories(path);
    std::ofstream(path / "wave.script") << "def wave():\n  sleep(0.5)\n  textmsg(\"done\")\nend\n";
  }
  ~ProgramDir() { std::filesystem::remove_all(path); }
};

// A hand-written loopback listener that plays a broken peer: it sends `greeting` (if any) on
// accept and answers every received line with `reply` (or stays silent).
class FakePeer {
 public:
  FakePeer(std::optional<std::string> greeting, std::optional<std::string> reply)
      : greeting_(std::move(greeting)), reply_(std::move(reply)) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::listen(fd_, 4) != 0) {
      throw std::runtime_error("FakePeer: cannot listen on loopback");
    }
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~FakePeer() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  std::uint16_t port() const { return port_; }

 private:
  void run() {
    int client = -1;
    std::string pending;
    while (!stop_) {
      pollfd p{client < 0 ? fd_ : client, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      if (client < 0) {
        client = ::accept(fd_, nullptr, nullptr);
        if (client >= 0 && greeting_) send_text(client, *greeting_);
        continue;
      }
      char buf[256];
      const ssize_t n = ::recv(client, buf, sizeof buf, 0);
      if (n <= 0) {
        ::close(client);
        client = -1;
        continue;
      }
      pending.append(buf, static_cast<std::size_t>(n));
      for (std::size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
        pending.erase(0, nl + 1);
        if (reply_) send_text(client, *reply_ + "\n");
      }
    }
    if (client >= 0) ::close(client);
  }
  static void send_text(int fd, const std::string& text) {
    static_cast<void>(::send(fd, text.data(), text.size(), MSG_NOSIGNAL));
  }

  std::optional<std::string> greeting_, reply_;
  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

template <class F>
DashboardError dashboard_error(F&& f) {
  try {
    f();
  } catch (const DashboardError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a DashboardError";
  return DashboardError(DashboardError::Kind::kUnexpectedReply, "none thrown");
}

template <class F>
ConnectionError connection_error(F&& f) {
  try {
    f();
  } catch (const ConnectionError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ConnectionError";
  return ConnectionError(ConnectionError::Kind::kIo, "none thrown");
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST(DashboardClient, EveryCommandAgainstTheSimulator) {
  ProgramDir dir;
  sim::SimController c(kinematics::builtin_robot_model("ur5"), powered_off());
  sim::DashboardServerOptions o;
  o.port = 0;
  o.program_directory = dir.path;
  sim::DashboardServer server(c, o);
  DashboardClient d("127.0.0.1", server.port(), quick());
  EXPECT_EQ(d.endpoint(), "127.0.0.1:" + std::to_string(server.port()));

  EXPECT_EQ(d.robotmode(), RobotMode::kPowerOff);
  EXPECT_EQ(d.safetymode(), SafetyMode::kNormal);
  EXPECT_EQ(d.get_loaded_program(), std::nullopt);
  EXPECT_EQ(d.polyscope_version(), "URSoftware 3.15.7.106331 (Mar 03 2023)");
  EXPECT_TRUE(d.is_in_remote_control());  // CB3: no Local/Remote mode

  const DashboardError missing = dashboard_error([&] { d.load("nothing.urp"); });
  EXPECT_EQ(missing.kind(), DashboardError::Kind::kCommandFailed);
  EXPECT_TRUE(contains(missing.what(), "'nothing.urp'")) << missing.what();
  d.load("wave.script");
  EXPECT_EQ(d.get_loaded_program(), "wave.script");

  const DashboardError not_powered = dashboard_error([&] { d.play(); });
  EXPECT_EQ(not_powered.kind(), DashboardError::Kind::kCommandFailed);
  EXPECT_TRUE(contains(not_powered.what(), "Failed to execute: play")) << not_powered.what();

  d.power_on();
  EXPECT_EQ(d.robotmode(), RobotMode::kIdle);
  d.brake_release();
  EXPECT_EQ(d.robotmode(), RobotMode::kRunning);

  d.play();
  c.step(2);
  EXPECT_TRUE(d.running());
  ProgramState state = d.program_state();
  EXPECT_EQ(state.state, ProgramState::State::kPlaying);
  EXPECT_EQ(state.program, "wave");
  d.pause();
  c.step(2);
  EXPECT_EQ(d.program_state().state, ProgramState::State::kPaused);
  d.play();  // resumes
  c.step(2);
  EXPECT_EQ(d.program_state().state, ProgramState::State::kPlaying);
  d.stop();
  c.step(2);
  EXPECT_FALSE(d.running());
  state = d.program_state();
  EXPECT_EQ(state.state, ProgramState::State::kStopped);
  EXPECT_EQ(state.program, "wave.script");
  const DashboardError nothing_to_pause = dashboard_error([&] { d.pause(); });
  EXPECT_EQ(nothing_to_pause.kind(), DashboardError::Kind::kCommandFailed);

  d.close_safety_popup();
  d.unlock_protective_stop();  // no protective stop: the simulator accepts it anyway
  EXPECT_EQ(d.request("dance"), "could not understand: 'dance'");
  EXPECT_THROW(d.request("robotmode\npower off"), std::invalid_argument);

  d.power_off();
  EXPECT_EQ(d.robotmode(), RobotMode::kPowerOff);
  d.quit();
  EXPECT_EQ(connection_error([&] { d.robotmode(); }).kind(), ConnectionError::Kind::kClosed);
}

TEST(DashboardClient, BringUpFromPowerOffAndWhenAlreadyRunning) {
  sim::SimController c(kinematics::builtin_robot_model("ur5"), powered_off());
  sim::DashboardServerOptions o;
  o.port = 0;
  sim::DashboardServer server(c, o);
  DashboardClient d("127.0.0.1", server.port(), quick());
  d.bring_up(Millis(10000));
  EXPECT_EQ(d.robotmode(), RobotMode::kRunning);
  EXPECT_EQ(c.state().robot_mode, sim::RobotMode::kRunning);
  d.bring_up(Millis(10000));  // nothing to do
  EXPECT_EQ(c.state().robot_mode, sim::RobotMode::kRunning);
  EXPECT_TRUE(c.send_program("def p():\n  sync()\nend\n"));  // the robot takes programs now
}

TEST(DashboardClient, BringUpTimesOutOrRefusesNamingTheMode) {
  {
    FakePeer booting("Connected: Universal Robots Dashboard Server\n", "Robotmode: BOOTING");
    DashboardClient d("127.0.0.1", booting.port(), quick());
    const DashboardError e = dashboard_error([&] { d.bring_up(Millis(300)); });
    EXPECT_EQ(e.kind(), DashboardError::Kind::kTimeout);
    EXPECT_TRUE(contains(e.what(), "still BOOTING")) << e.what();
  }
  FakePeer confirm("Connected: Universal Robots Dashboard Server\n", "Robotmode: CONFIRM_SAFETY");
  DashboardClient d("127.0.0.1", confirm.port(), quick());
  const DashboardError e = dashboard_error([&] { d.bring_up(Millis(5000)); });
  EXPECT_EQ(e.kind(), DashboardError::Kind::kWrongState);
  EXPECT_TRUE(contains(e.what(), "confirm the safety configuration")) << e.what();
}

TEST(DashboardClient, UnlockWithinFiveSecondsIsADistinctRefusal) {
  // The controller's clock does not advance here (nothing steps it), so the stop stays younger
  // than 5 s: every unlock is refused and the recovery runs out of time.
  sim::SimController c(kinematics::builtin_robot_model("ur5"));
  sim::DashboardServerOptions o;
  o.port = 0;
  sim::DashboardServer server(c, o);
  DashboardClient d("127.0.0.1", server.port(), quick());
  c.trigger_protective_stop("test");
  EXPECT_EQ(d.safetymode(), SafetyMode::kProtectiveStop);
  const DashboardError early = dashboard_error([&] { d.unlock_protective_stop(); });
  EXPECT_EQ(early.kind(), DashboardError::Kind::kUnlockTooEarly);
  EXPECT_TRUE(contains(early.what(), "5 s")) << early.what();
  const DashboardError timeout = dashboard_error([&] { d.recover_protective_stop(Millis(1200)); });
  EXPECT_EQ(timeout.kind(), DashboardError::Kind::kTimeout);
  EXPECT_TRUE(contains(timeout.what(), "refused to unlock")) << timeout.what();
  EXPECT_EQ(d.safetymode(), SafetyMode::kProtectiveStop);
}

TEST(DashboardClient, RecoversFromARealProtectiveStopAfterFiveSeconds) {
  sim::SimController c(kinematics::builtin_robot_model("ur5"));
  sim::DashboardServerOptions o;
  o.port = 0;
  sim::DashboardServer server(c, o);
  DashboardClient d("127.0.0.1", server.port(), quick());
  EXPECT_FALSE(d.recover_protective_stop(Millis(1000)));  // nothing to recover from

  const std::string spin = "def spin():\n  while True:\n    sync()\n  end\nend\n";
  ASSERT_TRUE(c.send_program(spin));
  c.start_realtime();
  c.trigger_protective_stop("joint 3 deviation");
  EXPECT_EQ(d.safetymode(), SafetyMode::kProtectiveStop);
  EXPECT_FALSE(c.send_program(spin));  // and the controller takes none until unlocked
  EXPECT_TRUE(d.recover_protective_stop(Millis(30000)));  // the controller's 5 s pass first
  EXPECT_EQ(d.safetymode(), SafetyMode::kNormal);
  EXPECT_TRUE(c.send_program(spin));  // what the caller does next: resend its program
  c.stop_realtime();
}

TEST(DashboardClient, RecoveryRefusesStopsThatAreNotProtectiveStops) {
  // A peer that reports an emergency stop: only the operator can clear it.
  FakePeer peer("Connected: Universal Robots Dashboard Server\n",
                "Safetymode: ROBOT_EMERGENCY_STOP");
  DashboardClient d("127.0.0.1", peer.port(), quick());
  const DashboardError e = dashboard_error([&] { d.recover_protective_stop(Millis(1000)); });
  EXPECT_EQ(e.kind(), DashboardError::Kind::kWrongState);
  EXPECT_TRUE(contains(e.what(), "ROBOT_EMERGENCY_STOP")) << e.what();
}

TEST(DashboardClient, LocalControlRefusalTellsToSwitchToRemoteControl) {
  sim::SimController c(kinematics::builtin_robot_model("ur5e"), powered_off());
  sim::DashboardServerOptions o;
  o.port = 0;
  o.remote_control = false;
  sim::DashboardServer server(c, o);
  DashboardClient d("127.0.0.1", server.port(), quick());
  EXPECT_FALSE(d.is_in_remote_control());
  EXPECT_EQ(d.robotmode(), RobotMode::kPowerOff);  // queries still answer
  const DashboardError e = dashboard_error([&] { d.power_on(); });
  EXPECT_EQ(e.kind(), DashboardError::Kind::kLocalControl);
  EXPECT_TRUE(contains(e.what(), "Switch the teach pendant to Remote Control")) << e.what();
  EXPECT_TRUE(contains(e.what(), "'power on'")) << e.what();
  EXPECT_EQ(dashboard_error([&] { d.load("x.urp"); }).kind(), DashboardError::Kind::kLocalControl);
  EXPECT_EQ(dashboard_error([&] { d.bring_up(Millis(1000)); }).kind(),
            DashboardError::Kind::kLocalControl);
  EXPECT_EQ(c.state().robot_mode, sim::RobotMode::kPowerOff);  // nothing was changed
  EXPECT_EQ(d.polyscope_version(), "URSoftware 5.11.1.108318 (Jun 01 2021)");
}

TEST(DashboardClient, WrongGreetingIsNotADashboardServer) {
  FakePeer peer("SSH-2.0-OpenSSH_9.2p1 Debian-2\r\n", std::nullopt);
  const DashboardError e =
      dashboard_error([&] { DashboardClient d("127.0.0.1", peer.port(), quick()); });
  EXPECT_EQ(e.kind(), DashboardError::Kind::kNotDashboard);
  EXPECT_TRUE(contains(e.what(), "is not a UR dashboard server")) << e.what();
  EXPECT_TRUE(contains(e.what(), "SSH-2.0")) << e.what();
  EXPECT_TRUE(contains(e.what(), "29999")) << e.what();
}

TEST(DashboardClient, SilentPeerTimesOutInsteadOfHanging) {
  FakePeer peer(std::nullopt, std::nullopt);
  DashboardOptions o = quick();
  o.reply_timeout = Millis(300);
  const ConnectionError e =
      connection_error([&] { DashboardClient d("127.0.0.1", peer.port(), o); });
  EXPECT_EQ(e.kind(), ConnectionError::Kind::kTimeout);
  EXPECT_TRUE(contains(e.what(), "no greeting")) << e.what();
}

TEST(DashboardClient, PeerThatStopsAnsweringTimesOutAndClosesTheConnection) {
  FakePeer peer("Connected: Universal Robots Dashboard Server\n", std::nullopt);
  DashboardOptions o = quick();
  o.reply_timeout = Millis(300);
  DashboardClient d("127.0.0.1", peer.port(), o);
  const ConnectionError e = connection_error([&] { d.robotmode(); });
  EXPECT_EQ(e.kind(), ConnectionError::Kind::kTimeout);
  EXPECT_TRUE(contains(e.what(), "'robotmode'")) << e.what();
  // A late reply must not be read as the next command's answer: the connection is gone.
  EXPECT_EQ(connection_error([&] { d.safetymode(); }).kind(), ConnectionError::Kind::kClosed);
  EXPECT_THROW(d.bring_up(Millis(1000)), ConnectionError);
}

TEST(DashboardClient, UnexpectedReplyNamesCommandReplyAndExpectation) {
  FakePeer peer("Connected: Universal Robots Dashboard Server\n", "banana");
  DashboardClient d("127.0.0.1", peer.port(), quick());
  const DashboardError mode = dashboard_error([&] { d.robotmode(); });
  EXPECT_EQ(mode.kind(), DashboardError::Kind::kUnexpectedReply);
  EXPECT_TRUE(contains(mode.what(), "'robotmode'")) << mode.what();
  EXPECT_TRUE(contains(mode.what(), "'banana'")) << mode.what();
  EXPECT_TRUE(contains(mode.what(), "Robotmode: <NO_CONTROLLER")) << mode.what();
  const DashboardError power = dashboard_error([&] { d.power_on(); });
  EXPECT_EQ(power.kind(), DashboardError::Kind::kUnexpectedReply);
  EXPECT_TRUE(contains(power.what(), "'Powering on'")) << power.what();
  EXPECT_EQ(dashboard_error([&] { d.program_state(); }).kind(),
            DashboardError::Kind::kUnexpectedReply);
  EXPECT_EQ(dashboard_error([&] { d.load("a.urp"); }).kind(),
            DashboardError::Kind::kUnexpectedReply);
}

TEST(DashboardClient, ConnectionRefused) {
  // A port that was free a moment ago and has no listener.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  const std::uint16_t port = ntohs(a.sin_port);
  ::close(fd);
  const ConnectionError e =
      connection_error([&] { DashboardClient d("127.0.0.1", port, quick()); });
  EXPECT_EQ(e.kind(), ConnectionError::Kind::kConnect);
  EXPECT_TRUE(contains(e.what(), std::to_string(port))) << e.what();
}
