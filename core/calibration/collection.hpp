#pragma once

#include <Eigen/Geometry>
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/calibration/board.hpp"
#include "core/calibration/camera_model.hpp"
#include "core/calibration/hand_eye.hpp"
#include "core/calibration/viewpoints.hpp"
#include "core/kinematics/robot_model.hpp"

namespace drawerbench::calibration {

// What guided collection needs from the robot and the camera; the application connects them to
// RTDE + primary interface and to a camera source (or to the simulated cell).
struct RobotReading {
  kinematics::Joints q{};
  Eigen::Isometry3d T_B_T = Eigen::Isometry3d::Identity();  // actual TCP pose
  double max_joint_speed = 0.0;                             // rad/s, largest |qd|
  double timestamp_s = 0.0;                                 // controller time
};

class CalibrationRobot {
 public:
  virtual ~CalibrationRobot() = default;
  virtual RobotReading read() = 0;  // the newest state
  // Moves to q (joint move) and returns when the motion ended; throws std::runtime_error with the
  // controller's reason when it fails (protective stop, program error, lost connection).
  virtual void move_to(const kinematics::Joints& q) = 0;
  virtual void wait(double seconds) = 0;  // on the robot's clock
};

class CalibrationCamera {
 public:
  virtual ~CalibrationCamera() = default;
  // One image taken now; nullopt when the camera delivered none (frame lost).
  virtual std::optional<GreyImage> grab() = 0;
};

struct CollectOptions {
  double still_speed_rad_s = 0.002;  // the robot counts as still below this joint speed
  double settle_s = 0.3;             // ... for this long before the image
  double still_timeout_s = 10.0;
  double max_pose_change_m = 2e-4;  // TCP pose before vs after the image
  double max_pose_change_deg = 0.02;
  int min_corners = 6;
};

struct SampleAttempt {
  bool accepted = false;
  std::string reason;  // why it was rejected
  HandEyeSample sample;
  std::optional<GreyImage> image;  // what the camera delivered (for a live overlay)
};

// One sample at the robot's current pose: waits until it stands still, reads the pose, takes the
// image, reads the pose again (a change means the robot moved: rejected), and finds the board.
SampleAttempt collect_sample(CalibrationRobot& robot, CalibrationCamera& camera,
                             const BoardConfig& board, const CameraIntrinsics& intrinsics,
                             const CollectOptions& options, const std::string& name);

struct AutoCalibrationOptions {
  std::size_t samples = 15;
  CollectOptions collect;
  ViewpointOptions viewpoints;
  WorkcellModel cell;
  HandEyeOptions solve;
  // First samples: the start pose and small wrist turns (rad) that keep the board in view; they
  // give a rough T_T_C to plan the rest from.
  std::vector<kinematics::Joints> bootstrap_offsets = {{0, 0, 0, 0, 0, 0},
                                                       {0, 0, 0, 0.18, 0, 0},
                                                       {0, 0, 0, 0, 0.18, 0},
                                                       {0, 0, 0, 0, 0, 0.35},
                                                       {0, 0, 0, -0.15, -0.15, -0.3}};
  std::function<void(const std::string&)> progress;
  // Every image taken, with the board found in it (its corners, or the problem) and whether the
  // sample was accepted: the GUI's live detection overlay.
  std::function<void(const std::string& name, const GreyImage& image,
                     const BoardDetection& detection, bool accepted, const std::string& reason)>
      on_image;
  const std::atomic<bool>* cancel = nullptr;
};

struct AutoCalibrationResult {
  std::vector<HandEyeSample> samples;  // accepted, in order
  std::vector<std::string> rejected;   // "name: reason"
  std::vector<kinematics::Joints> visited;
  ViewpointPlan plan;
  HandEyeResult result;
};

// The automatic mode: bootstrap samples around the start configuration, a rough hand-eye from
// them, viewpoints planned around the board (checked for IK, limits, collisions), the robot
// driven through them, and the final solve. Throws std::runtime_error when cancelled or when the
// robot fails, InputError when too few samples succeed.
AutoCalibrationResult auto_calibrate(CalibrationRobot& robot, CalibrationCamera& camera,
                                     const kinematics::RobotModel& model, const BoardConfig& board,
                                     const CameraIntrinsics& intrinsics,
                                     const AutoCalibrationOptions& options);

}  // namespace drawerbench::calibration
