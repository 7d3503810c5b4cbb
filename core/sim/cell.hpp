#pragma once

#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/kinematics/robot_model.hpp"
#include "core/sim/devices/robotiq_gripper.hpp"
#include "core/sim/force_mode.hpp"
#include "core/sim/scenario.hpp"

namespace drawerbench::sim {

// One moving part of a cabinet: a drawer (prismatic, opens along -x_A) or a door (revolute).
struct ArticulationState {
  std::string name;  // "cabinet/drawer"
  bool door = false;
  double position = 0.0;  // m (drawer opening) or rad (door angle)
  double velocity = 0.0;
  double min = 0.0, max = 0.0;
  Eigen::Isometry3d front_pose = Eigen::Isometry3d::Identity();  // T_B_A now
  Eigen::Vector3d rail_force = Eigen::Vector3d::Zero();  // load on the rails or hinges, base frame
};

// One box of the cell's geometry as it is now (base frame): a carcass, a front, a drawer box,
// a handle part, a door panel or an obstacle. Cameras render these; contacts use them.
struct CellBox {
  std::string name;          // "cabinet/lower front", "cabinet/lower handle", "table"
  std::string articulation;  // the drawer or door it moves with ("" = static)
  enum class Kind { kCarcass, kFront, kDrawerBox, kHandle, kPanel, kObstacle };
  Kind kind = Kind::kObstacle;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // centre, base frame
  Eigen::Vector3d size = Eigen::Vector3d::Zero();          // full extents
  Appearance appearance;
};

// What the cell did in the last step.
struct CellReport {
  Vector6d flange_wrench = Vector6d::Zero();  // environment on the tool, base frame, about flange
  double contact_force_n = 0.0;               // largest contact force this step
  std::string contact_part;                   // "gripper finger A / cabinet/drawer0 front"
  bool self_collision = false;
  std::string self_collision_part;
  bool grasping = false;
  std::string grasped;  // articulation name
  double coupling_force_n = 0.0;
  bool slipped = false;  // the grasp was lost this step
};

// The simulated cell's mechanics at the controller rate (sub-stepped internally): cabinets with
// drawers and doors, the tool (gripper fingers and body, camera and its holder) as sphere sets,
// contacts as penalty springs, the gripper's grasp as a spring-damper to the handle, and the
// FT 300-S sensor. All poses are in the robot's base frame B. Deterministic: the same inputs
// and seed give the same results.
class SimCell {
 public:
  explicit SimCell(const Scenario& scenario);
  ~SimCell();
  SimCell(const SimCell&) = delete;
  SimCell& operator=(const SimCell&) = delete;

  // Advances the world by h seconds with the flange at T_B_F moving with linear velocity v and
  // angular velocity w (base frame).
  void step(double h, const Eigen::Isometry3d& T_B_F, const Eigen::Vector3d& v,
            const Eigen::Vector3d& w);
  // Once per controller cycle: the gripper's fingers and grasp, and the self-collision check of
  // the camera holder against the forearm.
  void cycle(double dt, const kinematics::Joints& q, const Eigen::Isometry3d& T_B_F);

  const CellReport& report() const { return report_; }
  std::vector<ArticulationState> articulations() const;
  std::vector<CellBox> boxes() const;
  // Puts a drawer or door at a position (clamped to its range), at rest; for demonstrations
  // and tests. Throws std::invalid_argument for an unknown name.
  void set_articulation_position(const std::string& name, double position);
  RobotiqGripper& gripper() { return *gripper_; }
  const RobotiqGripper& gripper() const { return *gripper_; }
  const Scenario& scenario() const { return scenario_; }

  // The FT 300-S's raw reading in the sensor frame (N, N m): external wrench on the tool plus the
  // tool's weight, bias, drift and noise. advance_sensor() draws this step's noise.
  void advance_sensor(double dt, const Eigen::Isometry3d& T_B_F);
  Vector6d sensor_wrench() const { return sensor_reading_; }
  // The reading low-passed over about 0.1 s: what zeroing the sensor averages.
  Vector6d sensor_wrench_filtered() const { return sensor_filtered_; }
  // The weight of a payload (mass at cog in F, as set_payload gives it) in the sensor frame.
  Vector6d payload_wrench(const Eigen::Isometry3d& T_B_F, double mass_kg,
                          const Eigen::Vector3d& cog_m) const;
  // A sensor-frame wrench as a base-frame wrench at a TCP (torque about the TCP).
  Vector6d sensor_to_tcp(const Eigen::Isometry3d& T_B_F, const Eigen::Isometry3d& T_F_TCP,
                         const Vector6d& sensor) const;

  struct Impl;

 private:
  Scenario scenario_;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<RobotiqGripper> gripper_;
  CellReport report_;
  Vector6d sensor_reading_ = Vector6d::Zero();
  Vector6d sensor_filtered_ = Vector6d::Zero();
  bool sensor_started_ = false;
};

}  // namespace drawerbench::sim
