#pragma once
// A trial on a robot at an address (a real UR5, or the simulator served as one): the model
// detected from a demonstration, the calibration file and the demonstration's capture pose go
// to the planner with the robot's joints as RTDE reports them; the execution runs through
// RTDE, the primary interface and the gripper's Modbus TCP. No camera source is connected, so
// verification falls back on the robot's own travel (the events say so). `drawerctl run` and
// the GUI's real-robot mode use it.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "app/session/trial_hooks.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/planning/trial_plan.hpp"
#include "core/vision/detector.hpp"
#include "core/workflow/workspace.hpp"

namespace drawerbench::session {

struct RobotTrialConfig {
  std::string host;
  std::uint16_t rtde_port = 30004, primary_port = 30001, gripper_port = 502;
  std::string gripper_host;   // default: host
  std::string robot = "ur5";  // built-in model (ur5: CB3, ur5e: e-Series)
  vision::DetectionResult model;
  std::string model_source = "model";  // for messages (the file name)
  calibration::CalibrationFile calibration;
  std::string calibration_source = "calibration";
  std::filesystem::path demo_dir;  // the demonstration: its first frame's capture pose
  double lateral_limit_n = 40.0, axial_limit_n = 80.0;
  double waypoint_speed_m_s = 0.2;  // between the opening and closing waypoints (thesis: v = 0.2)
};

class RobotTrial {
 public:
  RobotTrial(RobotTrialConfig config, std::filesystem::path folder, std::string folder_name,
             TrialHooks hooks = {});
  ~RobotTrial();
  RobotTrial(const RobotTrial&) = delete;
  RobotTrial& operator=(const RobotTrial&) = delete;

  // Connects RTDE, primary and the gripper and waits for the robot's first state (2 s;
  // std::runtime_error naming the host otherwise).
  void connect();
  // plan_from_model from the robot's joints now: an infeasible plan is kept as the refusal;
  // InputError (no calibration, unusable quality, an unknown or unplannable model) is thrown.
  // The opening and step the next plan() uses (defaults: the demonstration's, 5 cm / 5 deg).
  void set_plan_adjustments(const PlanAdjustments& adjustments);
  void plan();
  void execute();  // TrialRunner::run when the plan is feasible
  // Adds the trial to the workspace; JSON: feasible, completed, failed_step, comment, opening,
  // forces, logs.
  nlohmann::json finish(workflow::Workspace& workspace);

  const std::optional<planning::TrialPlan>& trial_plan() const;
  const std::string& plan_refusal() const;
  const std::optional<workflow::TrialResult>& result() const;
  Eigen::Isometry3d capture_T_B_T() const;
  const kinematics::RobotModel& robot_model() const;
  std::optional<kinematics::Joints> q_now() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drawerbench::session
