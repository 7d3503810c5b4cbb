#pragma once
// The workflow's and the calibration's ports over a UR controller's own protocols: RTDE for
// state, the primary interface for programs, the Robotiq gripper's Modbus TCP. The same classes
// drive the embedded simulator and a real UR5: only the address differs.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/calibration/collection.hpp"
#include "core/workflow/trial_runner.hpp"

namespace drawerbench::robot {
class RtdeClient;
class PrimaryClient;
class RobotiqGripperClient;
}  // namespace drawerbench::robot

namespace drawerbench::session {

// RTDE (timestamp, actual_q, actual_TCP_pose, actual_TCP_force, safety_mode, the progress
// register) and the primary interface. A lost connection is reported by take_errors().
class UrTrialRobot : public workflow::TrialRobot {
 public:
  UrTrialRobot(const std::string& host, std::uint16_t rtde_port, std::uint16_t primary_port);
  ~UrTrialRobot() override;
  std::vector<workflow::RobotSample> take_samples() override;
  void send_program(const std::string& script) override;
  std::vector<std::string> take_errors() override;
  void set_input_register(int value) override;
  void stop() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The Robotiq 3-Finger over Modbus TCP (the simulator's server or the gripper's own).
class ModbusTrialGripper : public workflow::TrialGripper {
 public:
  ModbusTrialGripper(const std::string& host, std::uint16_t port);
  ~ModbusTrialGripper() override;
  void activate() override;
  void open() override;
  void close() override;
  // Position kPreshapePosition: on the 3-Finger Gripper (155 mm between opposing fingertips
  // fully open) about 82 mm, 62 mm between the finger pads: room for a bar handle and the
  // grasp's tolerance, half the span that could meet a neighbour's handle.
  void preshape() override;
  static constexpr int kPreshapePosition = 120;
  workflow::GripStatus status() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// No camera: verification falls back on the robot's own travel, and the events say so.
class NoTrialCamera : public workflow::TrialCamera {
 public:
  std::optional<vision::DepthSequence> frame() override { return std::nullopt; }
};

// Calibration moves and readings through RTDE + primary (movej programs, waiting on the
// controller's clock).
class UrCalibrationRobot : public calibration::CalibrationRobot {
 public:
  UrCalibrationRobot(const std::string& host, std::uint16_t rtde_port, std::uint16_t primary_port,
                     double speed, double acceleration);
  ~UrCalibrationRobot() override;
  calibration::RobotReading read() override;
  void move_to(const kinematics::Joints& q) override;
  void wait(double seconds) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drawerbench::session
