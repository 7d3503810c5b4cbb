#pragma once
// The embedded simulated cell: the controller with its RTDE, primary and (optionally) gripper
// servers on loopback, its wrist camera as the workflow's and the calibration's camera ports,
// and a hand-eye calibration made in it. drawerctl and the drawerbench GUI both use it.

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "core/calibration/board.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/calibration/collection.hpp"
#include "core/sim/devices/robotiq_modbus_server.hpp"
#include "core/sim/primary_server.hpp"
#include "core/sim/rtde_server.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/sim_camera.hpp"
#include "core/sim/sim_controller.hpp"
#include "core/workflow/trial_runner.hpp"

namespace drawerbench::session {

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

// The simulated wrist camera for the workflow: renders the cell as it is now (drawer and door
// positions from the controller) from where the robot's camera really is. lose_frames: the
// frame-loss fault (no frame ever).
class SimTrialCamera : public workflow::TrialCamera {
 public:
  SimTrialCamera(const sim::Scenario& scenario, const sim::SimController& controller,
                 std::uint64_t seed, bool lose_frames);
  std::optional<vision::DepthSequence> frame() override;

 private:
  const sim::Scenario& scenario_;
  const sim::SimController& controller_;
  sim::SimCell cell_;
  std::mt19937_64 rng_;
  bool lose_frames_ = false;
};

// The simulated wrist camera for calibration: colour only (the board is found in colour), with
// the L515's colour noise; remembers the true hand-eye transform of its last image.
class SimWristCamera : public calibration::CalibrationCamera {
 public:
  SimWristCamera(const sim::Scenario& scenario, const sim::SimController& controller,
                 std::uint64_t seed);
  std::optional<calibration::GreyImage> grab() override;
  Eigen::Isometry3d true_T_T_C() const { return last_T_B_T_.inverse() * last_T_B_C_; }
  const sim::CameraOptions& options() const { return camera_->options(); }

 private:
  const sim::Scenario& scenario_;
  const sim::SimController& controller_;
  sim::SimCell cell_;
  std::unique_ptr<sim::SimCamera> camera_;
  std::mt19937_64 rng_;
  Eigen::Isometry3d last_T_B_C_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d last_T_B_T_ = Eigen::Isometry3d::Identity();
};

// The simulated L515's factory intrinsics as calibration's type.
calibration::CameraIntrinsics intrinsics_from_render(const sim::render::Intrinsics& k);

// A scenario for calibration: the chosen cell with a board in front of the camera at the
// recording pose (0.5 m, facing the camera, tilted by a seeded few degrees).
sim::Scenario calibration_scenario(const std::string& name, std::uint64_t seed,
                                   const calibration::BoardConfig& board,
                                   Eigen::Isometry3d* T_B_C_start);

// The cell's boxes and the tool's spheres, for viewpoint planning.
calibration::WorkcellModel workcell_from(const sim::Scenario& scenario);

// Hand-eye calibration in the simulated cell: automatic viewpoints around a board, driven
// through RTDE + primary like a real robot. The true T_T_C comes with it.
struct SimHandEye {
  calibration::AutoCalibrationResult run;
  calibration::CameraIntrinsics intrinsics;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  double seconds = 0.0;
};
// on_image: every image taken with the board found in it (AutoCalibrationOptions::on_image).
SimHandEye simulated_hand_eye(
    const std::string& scenario, std::uint64_t seed, std::size_t samples, double speedup,
    const calibration::BoardConfig& board,
    const std::function<void(const std::string&)>& progress = {},
    const decltype(calibration::AutoCalibrationOptions::on_image)& on_image = {});

// `calibrate handeye --sim` for another command: the camera's factory intrinsics and T_T_C from
// automatic viewpoints in the scenario (with the default board); the errors against the truth.
calibration::CalibrationFile simulated_calibration(const std::string& scenario, std::uint64_t seed,
                                                   double speedup, double* error_translation_m,
                                                   double* error_rotation_deg);

}  // namespace drawerbench::session
