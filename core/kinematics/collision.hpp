#pragma once

#include <Eigen/Geometry>
#include <string>
#include <utility>
#include <vector>

#include "core/kinematics/robot_model.hpp"

namespace drawerbench::kinematics {

// A box the robot must keep away from (a cabinet, the table), base frame, centred.
struct ObstacleBox {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

// What may not be hit: obstacle boxes, the floor, the board itself, and the robot's own forearm
// (by the camera holder). The tool is a set of spheres in the TCP frame.
struct WorkcellModel {
  std::vector<ObstacleBox> obstacles;
  double floor_z_m = 0.0;     // base frame; spheres stay above it
  double clearance_m = 0.03;  // added to every sphere's radius
  std::vector<std::pair<Eigen::Vector3d, double>> tool_spheres;  // centre (TCP frame), radius
  // The spheres that can reach the robot's own forearm (the camera and its holder; the flange
  // and sensor sit next to the wrist and are left out), TCP frame.
  std::vector<std::pair<Eigen::Vector3d, double>> self_spheres;
  double forearm_radius_m = 0.045;
  // The arm's links (shoulder to elbow, elbow to wrist 1, wrist 1 to wrist 3) as capsules of
  // this radius against the obstacle boxes; 0 leaves them out.
  double arm_radius_m = 0.0;
};

// Why a configuration is unsafe ("" when it is safe): a sphere of the tool in an obstacle, under
// the floor, the camera holder against the forearm, or an arm link in an obstacle.
std::string collision_reason(const RobotModel& model, const Joints& q, const WorkcellModel& cell);

// Distance from a point to the segment a-b.
double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b);
// Whether a sphere overlaps a box.
bool sphere_in_box(const Eigen::Vector3d& centre, double radius, const ObstacleBox& box);

}  // namespace drawerbench::kinematics
