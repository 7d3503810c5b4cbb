#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "core/sim/scenario.hpp"

namespace drawerbench::sim {

// A scripted trial in the simulated cell on the fast clock: activate the gripper (pinch mode),
// approach the drawer's true grasp pose (optionally with an error), close the gripper, then open
// the drawer along a direction `misalignment_deg` off its true axis with the thesis's program,
// with or without force mode. What `drawerctl sim force-demo` and the cell's integration tests
// run.
struct CellTrialOptions {
  std::string drawer;  // "cabinet/drawer"; empty = the scenario's first drawer
  // Grasp error in the drawer frame A (x_A into the cabinet, z_A up), metres.
  Eigen::Vector3d grasp_error_m = Eigen::Vector3d::Zero();
  double misalignment_deg = 0.0;  // opening direction rotated about z_A
  double opening_m = 0.2;
  double step_m = 0.02;  // waypoint spacing
  bool force_mode = true;
  double timeout_s = 120.0;  // simulated seconds
};

struct CellTrialResult {
  bool grasped = false;                // the fingers hold the handle after closing
  std::array<int, 3> finger_status{};  // gDTA, gDTB, gDTC after closing
  int gripper_status = 0;              // gSTA after closing
  bool opened = false;                 // the opening program ran to its end
  double peak_lateral_n = 0.0;         // measured TCP force across the true axis, opening phase
  double rms_lateral_n = 0.0;
  double opening_m = 0.0;       // largest opening reached
  double peak_contact_n = 0.0;  // largest contact force (approach included)
  bool protective_stop = false;
  std::string stop_reason;
  std::string phase;  // where the trial ended: approach, grasp, open, done
  double sim_time_s = 0.0;
  std::vector<std::string> messages;  // controller events, in order
};

CellTrialResult run_cell_trial(const Scenario& scenario, const CellTrialOptions& options);

// The gripper register writes the trial uses (Robotiq 3-Finger, register = 2 bytes big-endian).
struct GripperCommand {
  static std::array<std::uint16_t, 3> activate();
  // Pinch mode, all fingers to `position` with speed and force (0..255).
  static std::array<std::uint16_t, 3> pinch(int position, int speed, int force);
};

}  // namespace drawerbench::sim
