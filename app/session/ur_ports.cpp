#include "app/session/ur_ports.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/geometry/ur_pose.hpp"
#include "core/robot/primary_client.hpp"
#include "core/robot/robotiq_gripper_client.hpp"
#include "core/robot/rtde_client.hpp"

namespace drawerbench::session {

using namespace std::chrono_literals;

namespace {

std::unique_ptr<robot::PrimaryClient> connect_primary(const std::string& host, std::uint16_t port) {
  robot::PrimaryClientOptions po;
  po.host = host;
  po.port = port;
  auto client = std::make_unique<robot::PrimaryClient>(po);
  client->connect();
  return client;
}

}  // namespace

// ---------------------------------------------------------------- UrTrialRobot

struct UrTrialRobot::Impl {
  std::unique_ptr<robot::RtdeClient> rtde;
  robot::OutputRecipe out;
  robot::InputRecipe in;
  std::unique_ptr<robot::PrimaryClient> primary;
  bool lost = false;
};

UrTrialRobot::UrTrialRobot(const std::string& host, std::uint16_t rtde_port,
                           std::uint16_t primary_port)
    : impl_(std::make_unique<Impl>()) {
  robot::RtdeClientOptions ro;
  ro.host = host;
  ro.port = rtde_port;
  ro.buffer_capacity = 20000;
  impl_->rtde = std::make_unique<robot::RtdeClient>(ro);
  impl_->rtde->connect();
  impl_->out =
      impl_->rtde->setup_outputs({"timestamp", "actual_q", "actual_TCP_pose", "actual_TCP_force",
                                  "safety_mode", "robot_mode", "output_int_register_24"});
  impl_->in = impl_->rtde->setup_inputs({"input_int_register_24"});
  impl_->rtde->send(impl_->in, {std::int32_t{0}});
  impl_->rtde->start();
  impl_->primary = connect_primary(host, primary_port);
}

UrTrialRobot::~UrTrialRobot() = default;

std::vector<workflow::RobotSample> UrTrialRobot::take_samples() {
  std::vector<workflow::RobotSample> out;
  const robot::OutputRecipe& r = impl_->out;
  for (const auto& p : impl_->rtde->take_all()) {
    workflow::RobotSample s;
    s.timestamp_s = p.get<double>(r, "timestamp");
    s.host_time_s = p.host_time_s;
    const auto& q = p.get<std::array<double, 6>>(r, "actual_q");
    for (std::size_t i = 0; i < 6; ++i) s.q[i] = q[i];
    s.T_B_T = geometry::to_isometry(
        geometry::UrPose::from_array(p.get<std::array<double, 6>>(r, "actual_TCP_pose")));
    s.tcp_force = p.get<std::array<double, 6>>(r, "actual_TCP_force");
    s.safety_mode = p.get<std::int32_t>(r, "safety_mode");
    s.robot_mode = p.get<std::int32_t>(r, "robot_mode");
    s.output_register = p.get<std::int32_t>(r, "output_int_register_24");
    out.push_back(s);
  }
  if (!impl_->rtde->connected()) impl_->lost = true;
  return out;
}

void UrTrialRobot::send_program(const std::string& script) { impl_->primary->send_script(script); }

std::vector<std::string> UrTrialRobot::take_errors() {
  std::vector<std::string> errors;
  for (const auto& e : impl_->primary->take_events()) {
    if (e.kind == robot::PrimaryEvent::Kind::kRuntimeException)
      errors.push_back("program error: " + e.text);
  }
  if (impl_->lost || !impl_->primary->connected()) {
    errors.push_back("lost the connection to the robot; every sample so far is in the force log");
  }
  return errors;
}

void UrTrialRobot::set_input_register(int value) {
  impl_->rtde->send(impl_->in, {std::int32_t{value}});
}

void UrTrialRobot::stop() {
  try {
    impl_->primary->send_script("def drawerbench_stop():\n  end_force_mode()\n  stopj(4)\nend\n");
  } catch (const std::exception&) {
    // The connection is gone; the controller stops a program whose client vanished anyway.
  }
}

// ---------------------------------------------------------------- ModbusTrialGripper

struct ModbusTrialGripper::Impl {
  std::unique_ptr<robot::RobotiqGripperClient> client;
  robot::GripResult last;
};

ModbusTrialGripper::ModbusTrialGripper(const std::string& host, std::uint16_t port)
    : impl_(std::make_unique<Impl>()) {
  robot::RobotiqGripperClientOptions o;
  o.host = host;
  o.port = port;
  impl_->client = std::make_unique<robot::RobotiqGripperClient>(o);
  impl_->client->connect();
}

ModbusTrialGripper::~ModbusTrialGripper() = default;

void ModbusTrialGripper::activate() {
  impl_->client->activate();
  impl_->client->set_mode(robot::GraspMode::kPinch);
}

void ModbusTrialGripper::open() {
  impl_->client->open(255, 150);
  impl_->last = impl_->client->wait_until_stopped();
}

void ModbusTrialGripper::preshape() {
  impl_->client->move(kPreshapePosition, 255, 150);
  impl_->last = impl_->client->wait_until_stopped();
}

void ModbusTrialGripper::close() {
  impl_->client->close(128, 200);  // as the thesis: moderate speed, firm force
  impl_->last = impl_->client->wait_until_stopped();
}

workflow::GripStatus ModbusTrialGripper::status() {
  workflow::GripStatus s;
  for (bool f : impl_->last.stopped_on_object) s.fingers_on_object += f ? 1 : 0;
  const robot::GripperStatus now = impl_->client->status();
  s.moving = now.motion_status == 0;
  if (now.fault != 0 && now.fault != 0x05 && now.fault != 0x06) s.fault = now.describe();
  return s;
}

// ---------------------------------------------------------------- UrCalibrationRobot

struct UrCalibrationRobot::Impl {
  double speed = 1.0, acceleration = 1.4;
  std::unique_ptr<robot::RtdeClient> rtde;
  robot::OutputRecipe recipe;
  std::unique_ptr<robot::PrimaryClient> primary;
};

UrCalibrationRobot::UrCalibrationRobot(const std::string& host, std::uint16_t rtde_port,
                                       std::uint16_t primary_port, double speed,
                                       double acceleration)
    : impl_(std::make_unique<Impl>()) {
  impl_->speed = speed;
  impl_->acceleration = acceleration;
  robot::RtdeClientOptions ro;
  ro.host = host;
  ro.port = rtde_port;
  impl_->rtde = std::make_unique<robot::RtdeClient>(ro);
  impl_->rtde->connect();
  impl_->recipe = impl_->rtde->setup_outputs(
      {"timestamp", "actual_q", "actual_qd", "actual_TCP_pose", "safety_mode"});
  impl_->rtde->start();
  impl_->primary = connect_primary(host, primary_port);
}

UrCalibrationRobot::~UrCalibrationRobot() = default;

calibration::RobotReading UrCalibrationRobot::read() {
  std::optional<robot::DataPackage> p = impl_->rtde->latest();
  for (int i = 0; !p && i < 200; ++i) {
    std::this_thread::sleep_for(10ms);
    p = impl_->rtde->latest();
  }
  if (!p) throw std::runtime_error("no RTDE data from the robot within 2 s");
  const robot::OutputRecipe& recipe = impl_->recipe;
  calibration::RobotReading r;
  const auto& q = p->get<std::array<double, 6>>(recipe, "actual_q");
  const auto& qd = p->get<std::array<double, 6>>(recipe, "actual_qd");
  for (std::size_t i = 0; i < 6; ++i) {
    r.q[i] = q[i];
    r.max_joint_speed = std::max(r.max_joint_speed, std::abs(qd[i]));
  }
  r.T_B_T = geometry::to_isometry(
      geometry::UrPose::from_array(p->get<std::array<double, 6>>(recipe, "actual_TCP_pose")));
  r.timestamp_s = p->get<double>(recipe, "timestamp");
  if (p->get<std::int32_t>(recipe, "safety_mode") != 1) {
    throw std::runtime_error("the robot is not in normal safety mode (safety_mode " +
                             std::to_string(p->get<std::int32_t>(recipe, "safety_mode")) +
                             "): check the pendant, clear the stop, then start again");
  }
  return r;
}

void UrCalibrationRobot::move_to(const kinematics::Joints& q) {
  std::ostringstream script;
  script << std::setprecision(10) << "def drawerbench_calibration_move():\n  movej([" << q[0];
  for (std::size_t i = 1; i < 6; ++i) script << ", " << q[i];
  script << "], a=" << impl_->acceleration << ", v=" << impl_->speed << ")\nend\n";
  const robot::ProgramRun run = impl_->primary->run_program(script.str(), 5000ms, 120000ms);
  if (!run.ok()) throw std::runtime_error("the calibration move failed: " + run.summary());
}

void UrCalibrationRobot::wait(double seconds) {
  const double t0 = read().timestamp_s;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<int>(seconds * 1000.0) + 5000);
  while (read().timestamp_s < t0 + seconds) {
    if (std::chrono::steady_clock::now() > deadline) {
      throw std::runtime_error("the robot's clock stopped (no RTDE data)");
    }
    std::this_thread::sleep_for(1ms);
  }
}

}  // namespace drawerbench::session
