#pragma once
// The embedded simulated cell for drawerctl's simulator modes: the controller with its RTDE,
// primary and (optionally) gripper servers on loopback, and a calibration made in it.

#include <cstdint>
#include <memory>
#include <string>

#include "core/calibration/calibration_file.hpp"
#include "core/sim/devices/robotiq_modbus_server.hpp"
#include "core/sim/primary_server.hpp"
#include "core/sim/rtde_server.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/sim_controller.hpp"

namespace drawerbench::cli {

struct SimCellServers {
  SimCellServers(const sim::Scenario& scenario, double speedup, bool with_gripper = false);
  ~SimCellServers();
  SimCellServers(const SimCellServers&) = delete;
  SimCellServers& operator=(const SimCellServers&) = delete;
  std::unique_ptr<sim::SimController> controller;
  std::unique_ptr<sim::RtdeServer> rtde;
  std::unique_ptr<sim::PrimaryServer> primary;
  std::unique_ptr<sim::RobotiqModbusServer> gripper;  // when asked for
};

// `calibrate handeye --sim` for another command: the camera's factory intrinsics and T_T_C from
// automatic viewpoints in the scenario (with a board added); the errors against the truth.
calibration::CalibrationFile simulated_calibration(const std::string& scenario, std::uint64_t seed,
                                                   double speedup, double* error_translation_m,
                                                   double* error_rotation_deg);

}  // namespace drawerbench::cli
