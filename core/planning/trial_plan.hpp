#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/kinematics/collision.hpp"
#include "core/kinematics/robot_model.hpp"

namespace drawerbench::planning {

// What the planner needs from a detected drawer or door, the calibration and the capture.
struct TrialPlanInput {
  Eigen::Isometry3d T_C_A = Eigen::Isometry3d::Identity();  // canonical front frame (closed)
  double width_m = 0.0, height_m = 0.0;
  std::optional<Eigen::Vector3d> handle_C;  // the handle's centre, camera frame
  double largest_opening_seen_m = 0.0;      // drawers: from the demonstration
  // Doors (plan_door_trial): the hinge line in the camera frame (a point on it and its
  // direction, either sign) and the largest angle the demonstration showed.
  std::optional<Eigen::Vector3d> hinge_point_C, hinge_axis_C;
  double largest_angle_seen_rad = 0.0;
  Eigen::Isometry3d T_T_C = Eigen::Isometry3d::Identity();          // hand-eye
  Eigen::Isometry3d T_T_G = Eigen::Isometry3d::Identity();          // TCP-to-gripper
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
  // The tool in the TCP frame: body spheres (never in contact; the last two are the camera's holder
  // and the camera, also checked against the forearm) and fingertip spheres (which touch the handle
  // while grasping, so they are checked only on the way to the pre-grasp).
  std::vector<std::pair<Eigen::Vector3d, double>> body_spheres;
  std::vector<std::pair<Eigen::Vector3d, double>> fingertip_spheres;
  // The cabinet as far as the model tells: the carcass behind the front plane, extending this
  // far beyond the front on every side, and this deep.
  double carcass_margin_m = 0.30, carcass_depth_m = 0.40;
  // In front of the carcass beside the part, as far as the margin: other fronts' handles (and
  // knobs) may stand this far out. Checked on the way to the pre-grasp and at the pre-grasp and
  // retreat poses (the joint move from the capture pose may sweep past the neighbours).
  double handle_zone_m = 0.08;
  // Doors: the opening angle (default: the demonstration's largest angle - margin, at most
  // max_door_opening_rad), waypoints at most door_step_rad apart along the arc, and the panel
  // (a box this thick behind the front face, turning about the hinge) for the collision checks.
  std::optional<double> door_opening_rad;
  double door_margin_rad = 5.0 * M_PI / 180.0;
  double max_door_opening_rad = 60.0 * M_PI / 180.0;
  double min_door_opening_rad = 15.0 * M_PI / 180.0;
  double door_step_rad = 5.0 * M_PI / 180.0;
  double door_thickness_m = 0.02;
  double min_door_radius_m = 0.10;  // a handle closer to the hinge than this cannot open it
  // With the default angle: when a pose or path on the arc is not feasible, open only to the
  // last feasible waypoint before it (at least min_door_opening_rad; said in checks).
  bool door_open_as_far_as_feasible = true;
  std::vector<kinematics::ObstacleBox> extra_obstacles;  // base frame (table, walls)
  // The opening and closing waypoints must stay in reach this far across the path (the TCP's
  // x and y: force mode yields there, following the real part). The TCP holds the handle where
  // it grasped it, so the part leads it off the planned path by how far the real path strays
  // from the planned one at that state: a drawer's rails by the axis error times the opening
  // (3 deg: 5.2 cm per metre), a door's arc by the hinge's error times the angle (3 cm off: 3 cm
  // per radian). The margin at a waypoint is closed_compliance_margin_m (what force mode lags,
  // and the grasp's own error) plus that, at most compliance_margin_m (drawers) or
  // door_compliance_margin_m (doors).
  double closed_compliance_margin_m = 0.005;
  double compliance_margin_per_m = 0.0524;  // drawers: tan(3 deg), per metre of opening
  double door_compliance_margin_per_rad = 0.03;
  double compliance_margin_m = 0.015;
  double door_compliance_margin_m = 0.03;
  double floor_z_m = -0.05;
  double clearance_m = 0.02;
};

struct PlannedPose {
  std::string name;  // "pre-grasp", "grasp", "open 1", ..., "close 1", ..., "retreat"
  Eigen::Isometry3d T_B_T = Eigen::Isometry3d::Identity();
  kinematics::Joints q{};
  double opening_m = 0.0;  // the drawer's opening at this pose (doors: the handle's arc length)
  double angle_rad = 0.0;  // doors: the door's angle at this pose
};

// A door's hinge in the base frame: a point on the line and the unit axis about which a
// positive rotation opens the door (right-hand rule).
struct DoorHinge {
  Eigen::Vector3d point_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_B = Eigen::Vector3d::UnitZ();
  double handle_radius_m = 0.0;  // the grasp point's distance from the hinge line
  // The task frame at the closed door (base frame), at the grasp point: x along the door's
  // normal where the grasp point's path leaves it (axial: -x is the direction of opening),
  // z along the hinge (the side closest to z_A), y = z x x (radial, towards the hinge or away).
  Eigen::Isometry3d T_B_D0 = Eigen::Isometry3d::Identity();
};

struct TrialPlan {
  bool feasible = false;
  std::string failure;                                      // why not (empty when feasible)
  std::string failed_pose;                                  // the pose (or path) that failed
  Eigen::Isometry3d T_B_A = Eigen::Isometry3d::Identity();  // the drawer in the base frame
  Eigen::Isometry3d T_A_G = Eigen::Isometry3d::Identity();  // the grasp on the drawer
  double opening_m = 0.0, step_m = 0.0;      // doors: the handle's arc length and arc step
  std::optional<DoorHinge> door;             // set for a door plan
  double opening_rad = 0.0, step_rad = 0.0;  // doors: opening angle and angle step
  PlannedPose pregrasp, grasp, retreat;
  std::vector<PlannedPose> opening, closing;  // closing ends at the grasp pose
  std::vector<std::string> checks;            // what was checked, for the report
};

// The thesis's tool as spheres in the TCP (flange) frame: flange and F/T sensor, gripper body,
// camera and holder at the hand-eye position (the last body sphere, also checked against the
// forearm); fingertips 0.28 m out.
std::vector<std::pair<Eigen::Vector3d, double>> thesis_body_spheres(const Eigen::Isometry3d& T_T_C);
std::vector<std::pair<Eigen::Vector3d, double>> thesis_fingertip_spheres();

// The cabinet as the model tells it (base frame): the carcass behind the front plane, o's
// margins beyond the front on every side and o's depth deep; and the zone in front of the
// carcass beside the front where other fronts' handles stand (four slabs around the outline).
kinematics::ObstacleBox carcass_box(const Eigen::Isometry3d& T_B_A, double w, double h,
                                    const TrialPlanOptions& o);
std::vector<kinematics::ObstacleBox> handle_zone(const Eigen::Isometry3d& T_B_A, double w, double h,
                                                 const TrialPlanOptions& o);

// Grasp (eq. 3-13) at the handle, pre-grasp and retreat backed off along the approach axis,
// opening waypoints (eq. 3-7) and closing back to the grasp, then feasibility before anything
// moves: IK for every pose on one branch starting nearest q_now (no joint turning more than
// max_joint_step_rad between waypoints), joint limits, reach, and collisions of the tool and arm
// with the cabinet (from the model, at each pose's opening), the floor, extra obstacles and the
// forearm, along the joint path to the pre-grasp and the straight approach too. An infeasible
// plan says why and which pose. Throws std::invalid_argument for non-finite input or sizes.
TrialPlan plan_trial(const kinematics::RobotModel& model, const TrialPlanInput& input,
                     const TrialPlanOptions& options, const kinematics::Joints& q_now);

// The same for a door (input.hinge_point_C and hinge_axis_C required): the grasp at the handle
// as for a drawer (approach along the front's normal, the handle orientation picks the roll),
// the opening waypoints on the arc about the hinge line (the grasp pose turned about the hinge
// by k * step, steps of at most door_step_rad, up to the opening angle), the closing arc back to
// the grasp, release and retreat; every pose and path checked as plan_trial does, with the door
// panel turned to each pose's angle. Refuses (with the pose and the reason) a hinge not in the
// front's plane, a handle too close to the hinge and an opening angle below the minimum. With
// the default angle, an arc that becomes infeasible part-way is shortened to its last feasible
// waypoint when that is still at least min_door_opening_rad (checks says so).
TrialPlan plan_door_trial(const kinematics::RobotModel& model, const TrialPlanInput& input,
                          const TrialPlanOptions& options, const kinematics::Joints& q_now);

// The rigid motion that turns the door by angle_rad about its hinge (base frame).
Eigen::Isometry3d door_rotation(const DoorHinge& hinge, double angle_rad);
// The door's task frame at angle_rad: T_B_D0 turned with the door.
Eigen::Isometry3d door_task_frame(const DoorHinge& hinge, double angle_rad);
// The door's angle that a TCP pose holding the grasp implies: the TCP's rotation from the grasp
// pose, about the hinge axis.
double door_angle_from_tcp(const DoorHinge& hinge, const Eigen::Isometry3d& grasp_T_B_T,
                           const Eigen::Isometry3d& T_B_T);

}  // namespace drawerbench::planning
