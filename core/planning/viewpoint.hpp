#pragma once
// A second look: where the wrist camera should be to see a front straight on, whole and at a
// comfortable range, and whether the robot can get it there safely. Used when the detector was
// unsure of what it saw from the capture pose (seen far off the front's normal, the front out of
// the image, low confidence, or only a hypothesis): the thesis's failures came from such views.

#include <Eigen/Geometry>
#include <string>
#include <utility>
#include <vector>

#include "core/kinematics/collision.hpp"
#include "core/kinematics/robot_model.hpp"

namespace drawerbench::planning {

struct ViewpointRequest {
  Eigen::Isometry3d T_B_A = Eigen::Isometry3d::Identity();  // the front (canonical frame), base
  double width_m = 0.0, height_m = 0.0;
  bool door = false;      // a door's panel swings towards the camera by up to its width
  double travel_m = 0.0;  // drawers: how far it comes out towards the camera (0: unknown)
  Eigen::Isometry3d T_T_C = Eigen::Isometry3d::Identity();  // hand-eye
  // The camera's pinhole (pixels): the front must fit the image.
  int image_width = 640, image_height = 480;
  double fx = 606.77, fy = 607.19;
};

struct ViewpointOptions {
  double fill = 0.6;  // the front spans at most this fraction of the image's width and height
  double min_distance_m = 0.55, max_distance_m = 1.1;  // camera to the closed front's centre
  double max_joint_move_rad = 2.5;  // no joint turns more than this from where the robot is
  // Views tried in this order (degrees): straight on, then turned about the front's up axis
  // (pan) and its side axis (tilt, positive: from above); the first feasible one wins.
  std::vector<std::pair<double, double>> pan_tilt_deg{{0, 0},   {0, 12},  {0, -12},  {15, 0},
                                                      {-15, 0}, {15, 12}, {-15, 12}, {30, 0},
                                                      {-30, 0}, {0, 25},  {30, 15},  {-30, 15}};
  // The tool as spheres (TCP frame; the last two the camera holder and the camera, also kept
  // off the forearm); empty: thesis_body_spheres(T_T_C).
  std::vector<std::pair<Eigen::Vector3d, double>> body_spheres;
  double carcass_margin_m = 0.30, carcass_depth_m = 0.40;  // as TrialPlanOptions
  double handle_zone_m = 0.08;
  std::vector<kinematics::ObstacleBox> extra_obstacles;  // base frame
  double floor_z_m = -0.05;
  double clearance_m = 0.02;
};

struct ViewpointPlan {
  bool feasible = false;
  std::string failure;  // why no view was feasible (the straight-on view's reason first)
  Eigen::Isometry3d T_B_C = Eigen::Isometry3d::Identity();  // the camera
  Eigen::Isometry3d T_B_T = Eigen::Isometry3d::Identity();  // the TCP that puts it there
  kinematics::Joints q{};
  double distance_m = 0.0, pan_deg = 0.0, tilt_deg = 0.0;
  std::vector<std::string> checks;  // what was checked, for the events log
};

// The camera on the front's normal through its centre (or turned by the options' pan and tilt),
// looking at the centre with the front's up as the image's up, far enough for the front (and a
// drawer opened towards it, or a door's swinging panel) to fit the image and stay beyond the
// sensor's range limit. Feasible when the TCP pose has an IK solution near q_now within the joint
// limits, away from the wrist singularity and not stretched out, no joint turns more than
// max_joint_move_rad, and neither the pose nor the joint move to it brings the tool or the arm
// into the cabinet (as far as the model tells), the floor, the extra obstacles or the forearm.
// Throws std::invalid_argument for a non-finite pose or a size outside 1 cm .. 3 m.
ViewpointPlan plan_viewpoint(const kinematics::RobotModel& robot, const ViewpointRequest& request,
                             const ViewpointOptions& options, const kinematics::Joints& q_now);

}  // namespace drawerbench::planning
