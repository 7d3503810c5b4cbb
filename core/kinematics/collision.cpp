// Collision checks of the tool (spheres) and the forearm against boxes, the floor and itself.
#include "core/kinematics/collision.hpp"

#include <algorithm>

#include "core/kinematics/forward_kinematics.hpp"

namespace drawerbench::kinematics {

double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

bool sphere_in_box(const Eigen::Vector3d& c, double r, const ObstacleBox& box) {
  const Eigen::Vector3d local = box.pose.inverse() * c;
  const Eigen::Vector3d h = box.size / 2.0;
  const Eigen::Vector3d nearest = local.cwiseMax(-h).cwiseMin(h);
  return (local - nearest).norm() < r;
}

std::string collision_reason(const RobotModel& model, const Joints& q, const WorkcellModel& cell) {
  const Eigen::Isometry3d T_B_T = forward_kinematics(model, q);
  for (const auto& [centre, radius] : cell.tool_spheres) {
    const Eigen::Vector3d c = T_B_T * centre;
    const double r = radius + cell.clearance_m;
    if (c.z() - r < cell.floor_z_m) return "the tool would come within the clearance of the floor";
    for (const ObstacleBox& box : cell.obstacles) {
      if (sphere_in_box(c, r, box)) return "the tool would hit " + box.name;
    }
  }
  // The camera holder against the forearm (elbow to wrist 1).
  const auto frames = joint_frames(model, q);
  const Eigen::Vector3d elbow = frames[2].translation(), wrist1 = frames[3].translation();
  for (const auto& [centre, radius] : cell.self_spheres) {
    const Eigen::Vector3d c = T_B_T * centre;
    if (point_segment_distance(c, elbow, wrist1) < radius + cell.forearm_radius_m) {
      return "the tool would hit the robot's forearm";
    }
  }
  if (cell.arm_radius_m > 0.0) {
    static const char* kLinks[] = {"upper arm", "forearm", "wrist"};
    const std::pair<int, int> links[] = {{1, 2}, {2, 3}, {3, 5}};
    for (int l = 0; l < 3; ++l) {
      const Eigen::Vector3d a = frames[static_cast<std::size_t>(links[l].first)].translation();
      const Eigen::Vector3d b = frames[static_cast<std::size_t>(links[l].second)].translation();
      const int n = std::max(2, static_cast<int>((b - a).norm() / 0.04) + 1);
      for (int i = 0; i <= n; ++i) {
        const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(i) / n);
        for (const ObstacleBox& box : cell.obstacles) {
          if (sphere_in_box(p, cell.arm_radius_m, box)) {
            return std::string("the robot's ") + kLinks[l] + " would hit " + box.name;
          }
        }
      }
    }
  }
  return {};
}

}  // namespace drawerbench::kinematics
