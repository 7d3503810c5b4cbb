#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/calibration/board.hpp"
#include "core/calibration/camera_model.hpp"
#include "core/kinematics/collision.hpp"
#include "core/kinematics/robot_model.hpp"

namespace drawerbench::calibration {

using kinematics::collision_reason;
using kinematics::ObstacleBox;
using kinematics::WorkcellModel;

struct ViewpointOptions {
  std::size_t count = 10;
  double min_distance_m = 0.35, max_distance_m = 0.60;  // camera to board centre
  double min_tilt_deg = 10.0, max_tilt_deg = 35.0;      // view direction off the board's normal
  double max_roll_deg = 30.0;                           // about the optical axis
  double image_margin_px = 15.0;                        // the whole board stays this far inside
  double max_joint_step_rad = 1.6;                      // from the start configuration, any joint
  std::uint64_t seed = 1;
};

struct PlannedViewpoint {
  kinematics::Joints q{};
  Eigen::Isometry3d T_B_T = Eigen::Isometry3d::Identity();
  double tilt_deg = 0.0, roll_deg = 0.0, distance_m = 0.0;
};

struct ViewpointPlan {
  std::vector<PlannedViewpoint> viewpoints;  // in the order to visit them
  std::size_t candidates = 0;                // tried
  std::vector<std::string> rejections;       // why candidates were refused (counted by reason)
};

// Diverse camera poses around the board (tilted about varied axes, rolled, at varied
// distances), each checked before it is returned: IK on the start configuration's branch
// (nearest solution, no joint more than max_joint_step from the start), joint limits, the whole
// board inside the image, no collision at the viewpoint and along the joint-space path from the
// previous one. The camera side of the board is taken from `T_B_camera_now`.
ViewpointPlan plan_viewpoints(const kinematics::RobotModel& model,
                              const kinematics::Joints& q_start, const Eigen::Isometry3d& T_B_board,
                              const Eigen::Isometry3d& T_T_C,
                              const Eigen::Isometry3d& T_B_camera_now, const BoardConfig& board,
                              const CameraIntrinsics& intrinsics, const WorkcellModel& cell,
                              const ViewpointOptions& options);

}  // namespace drawerbench::calibration
