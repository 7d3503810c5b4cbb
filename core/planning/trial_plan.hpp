#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/kinematics/collision.hpp"
#include "core/kinematics/robot_model.hpp"

namespace drawerbench::planning {

// What the planner needs from a detected drawer, the calibration and the capture.
struct TrialPlanInput {
  Eigen::Isometry3d T_C_A = Eigen::Isometry3d::Identity();  // canonical front frame (closed)
  double width_m = 0.0, height_m = 0.0;
  std::optional<Eigen::Vector3d> handle_C;                  // the handle's centre, camera frame
  double largest_opening_seen_m = 0.0;                      // from the demonstration
  Eigen::Isometry3d T_T_C = Eigen::Isometry3d::Identity();  // hand-eye
  Eigen::Isometry3d T_T_G = Eigen::Isometry3d::Identity();  // TCP-to-gripper
  Eigen::Isometry3d capture_T_B_T = Eigen::Isometry3d::Identity();  // TCP at the capture
};

enum class HandleOrientation { kHorizontal, kVertical };

struct TrialPlanOptions {
  HandleOrientation handle = HandleOrientation::kHorizontal;  // a vertical bar turns the grasp 90°
  double handle_standoff_m = 0.035;  // grasp point in front of the face when no handle was seen
  std::optional<double> opening_m;   // default: the demonstration's largest opening - margin
  double opening_margin_m = 0.03;
  double min_opening_m = 0.05;
  double step_m = 0.05;              // opening waypoints at most this far apart (thesis: 5 cm)
  double pregrasp_backoff_m = 0.10;  // along the approach axis
  double retreat_m = 0.15;
  double max_joint_step_rad = 0.6;  // between consecutive waypoints: more is a branch flip
  // The tool in the TCP frame: body spheres (never in contact; the last one is the camera, also
  // checked against the forearm) and fingertip spheres (which
  // touch the handle while grasping, so they are checked only on the way to the pre-grasp).
  std::vector<std::pair<Eigen::Vector3d, double>> body_spheres;
  std::vector<std::pair<Eigen::Vector3d, double>> fingertip_spheres;
  // The cabinet as far as the model tells: the carcass behind the front plane, extending this
  // far beyond the front on every side, and this deep.
  double carcass_margin_m = 0.30, carcass_depth_m = 0.40;
  std::vector<kinematics::ObstacleBox> extra_obstacles;  // base frame (table, walls)
  double floor_z_m = -0.05;
  double clearance_m = 0.02;
};

struct PlannedPose {
  std::string name;  // "pre-grasp", "grasp", "open 1", ..., "close 1", ..., "retreat"
  Eigen::Isometry3d T_B_T = Eigen::Isometry3d::Identity();
  kinematics::Joints q{};
  double opening_m = 0.0;  // the drawer's opening at this pose
};

struct TrialPlan {
  bool feasible = false;
  std::string failure;                                      // why not (empty when feasible)
  std::string failed_pose;                                  // the pose (or path) that failed
  Eigen::Isometry3d T_B_A = Eigen::Isometry3d::Identity();  // the drawer in the base frame
  Eigen::Isometry3d T_A_G = Eigen::Isometry3d::Identity();  // the grasp on the drawer
  double opening_m = 0.0, step_m = 0.0;
  PlannedPose pregrasp, grasp, retreat;
  std::vector<PlannedPose> opening, closing;  // closing ends at the grasp pose
  std::vector<std::string> checks;            // what was checked, for the report
};

// The thesis's tool as spheres in the TCP (flange) frame: flange and F/T sensor, gripper body,
// camera and holder at the hand-eye position (the last body sphere, also checked against the
// forearm); fingertips 0.28 m out.
std::vector<std::pair<Eigen::Vector3d, double>> thesis_body_spheres(const Eigen::Isometry3d& T_T_C);
std::vector<std::pair<Eigen::Vector3d, double>> thesis_fingertip_spheres();

// Grasp (eq. 3-13) at the handle, pre-grasp and retreat backed off along the approach axis,
// opening waypoints (eq. 3-7) and closing back to the grasp, then feasibility before anything
// moves: IK for every pose on one branch starting nearest q_now (no joint turning more than
// max_joint_step_rad between waypoints), joint limits, reach, and collisions of the tool and arm
// with the cabinet (from the model, at each pose's opening), the floor, extra obstacles and the
// forearm, along the joint path to the pre-grasp and the straight approach too. An infeasible
// plan says why and which pose. Throws std::invalid_argument for non-finite input or sizes.
TrialPlan plan_trial(const kinematics::RobotModel& model, const TrialPlanInput& input,
                     const TrialPlanOptions& options, const kinematics::Joints& q_now);

}  // namespace drawerbench::planning
