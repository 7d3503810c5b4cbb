#include "core/planning/viewpoint.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/common/text.hpp"
#include "core/kinematics/inverse_kinematics.hpp"
#include "core/planning/trial_plan.hpp"

namespace drawerbench::planning {

namespace {

// The camera looking along `d` at `centre` from `distance`, the image's up as close to `up` as
// the view allows (optical frame: x right, y down, z forward).
Eigen::Isometry3d camera_at(const Eigen::Vector3d& centre, const Eigen::Vector3d& d,
                            const Eigen::Vector3d& up, double distance) {
  const Eigen::Vector3d z = d.normalized();
  Eigen::Vector3d down = -(up - up.dot(z) * z);
  if (down.norm() < 1e-6) down = z.unitOrthogonal();
  const Eigen::Vector3d y = down.normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = centre - distance * z;
  return T;
}

}  // namespace

ViewpointPlan plan_viewpoint(const kinematics::RobotModel& robot, const ViewpointRequest& r,
                             const ViewpointOptions& o, const kinematics::Joints& q_now) {
  if (!r.T_B_A.matrix().allFinite() || !r.T_T_C.matrix().allFinite()) {
    throw std::invalid_argument("plan_viewpoint: the front's pose or the hand-eye is not finite");
  }
  for (const double s : {r.width_m, r.height_m}) {
    if (!(s >= 0.01 && s <= 3.0)) {
      throw std::invalid_argument("plan_viewpoint: front size " + fixed(s, 3) +
                                  " m outside 0.01 .. 3 m");
    }
  }
  if (!(r.fx > 0 && r.fy > 0 && r.image_width > 0 && r.image_height > 0)) {
    throw std::invalid_argument("plan_viewpoint: the camera's pinhole is not set");
  }
  ViewpointPlan plan;
  // Far enough for the front to fit the image with room around it, for a drawer opened
  // towards the camera (or a door's panel swinging out by its width) to stay 0.3 m off it.
  const double fit = std::max(r.width_m * r.fx / (o.fill * r.image_width),
                              r.height_m * r.fy / (o.fill * r.image_height));
  const double swing = r.door ? r.width_m : (r.travel_m > 0.0 ? r.travel_m : 0.3);
  const double wanted = std::max({fit, swing + 0.3, o.min_distance_m});
  plan.distance_m = std::min(wanted, o.max_distance_m);
  plan.checks.push_back(
      "distance " + fixed(plan.distance_m, 2) + " m (the front fits at " + fixed(fit, 2) +
      " m, clear of its opening at " + fixed(swing + 0.3, 2) + " m" +
      (wanted > o.max_distance_m ? ", limited to " + fixed(o.max_distance_m, 2) : "") + ")");

  TrialPlanOptions cab;
  cab.carcass_margin_m = o.carcass_margin_m;
  cab.carcass_depth_m = o.carcass_depth_m;
  cab.handle_zone_m = o.handle_zone_m;
  kinematics::WorkcellModel cell;
  cell.obstacles.push_back(carcass_box(r.T_B_A, r.width_m, r.height_m, cab));
  for (const auto& b : handle_zone(r.T_B_A, r.width_m, r.height_m, cab))
    cell.obstacles.push_back(b);
  cell.obstacles.insert(cell.obstacles.end(), o.extra_obstacles.begin(), o.extra_obstacles.end());
  cell.floor_z_m = o.floor_z_m;
  cell.clearance_m = o.clearance_m;
  cell.tool_spheres = o.body_spheres.empty() ? thesis_body_spheres(r.T_T_C) : o.body_spheres;
  for (std::size_t i = cell.tool_spheres.size() >= 2 ? cell.tool_spheres.size() - 2 : 0;
       i < cell.tool_spheres.size(); ++i) {
    cell.self_spheres.push_back(cell.tool_spheres[i]);
  }
  for (const auto& s : thesis_fingertip_spheres()) cell.tool_spheres.push_back(s);
  cell.arm_radius_m = 0.06;

  const Eigen::Vector3d centre = r.T_B_A.translation();
  const Eigen::Matrix3d R = r.T_B_A.linear();
  const Eigen::Vector3d x_A = R.col(0), y_A = R.col(1), z_A = R.col(2);
  std::string first_failure;
  for (const auto& [pan, tilt] : o.pan_tilt_deg) {
    const double a = pan * M_PI / 180.0, b = tilt * M_PI / 180.0;
    // x_A points into the cabinet: the camera looks along it, turned about z_A, then about y_A
    // (a positive tilt looks down from above).
    const Eigen::Vector3d d = Eigen::AngleAxisd(a, z_A) * (Eigen::AngleAxisd(b, y_A) * x_A);
    const Eigen::Isometry3d T_B_C = camera_at(centre, d, z_A, plan.distance_m);
    const Eigen::Isometry3d T_B_T = T_B_C * r.T_T_C.inverse();
    const std::string view = "view pan " + fixed(pan, 0) + " deg, tilt " + fixed(tilt, 0) + " deg";
    std::string why;
    const auto solutions = kinematics::inverse_kinematics(robot, T_B_T);
    std::optional<kinematics::Joints> q;
    if (solutions.empty()) {
      why = kinematics::is_reachable(robot, T_B_T)
                ? "no inverse kinematics solution within the joint limits"
                : "out of the robot's reach";
    } else {
      q = kinematics::nearest_solution(robot, solutions, q_now);
      if (!q) why = "no solution within the joint limits near the robot's pose";
    }
    if (why.empty()) {
      for (std::size_t j = 0; j < 6 && why.empty(); ++j) {
        const double step = std::abs((*q)[j] - q_now[j]);
        if (step > o.max_joint_move_rad) {
          why = "joint " + std::to_string(j + 1) + " would turn " + fixed(step, 2) +
                " rad (limit " + fixed(o.max_joint_move_rad, 2) + ")";
        }
      }
    }
    if (why.empty() && std::abs(std::sin((*q)[4])) < 0.1)
      why = "too close to the wrist singularity (q5 = " + fixed((*q)[4], 3) + " rad)";
    if (why.empty() && std::abs(std::sin((*q)[2])) < 0.05)
      why = "the arm would be stretched out (q3 = " + fixed((*q)[2], 3) + " rad)";
    if (why.empty()) why = kinematics::collision_reason(robot, *q, cell);
    for (int s = 1; s < 20 && why.empty(); ++s) {
      kinematics::Joints mid{};
      for (std::size_t j = 0; j < 6; ++j) mid[j] = q_now[j] + ((*q)[j] - q_now[j]) * s / 20.0;
      const std::string w = kinematics::collision_reason(robot, mid, cell);
      if (!w.empty()) why = "on the way: " + w;
    }
    if (!why.empty()) {
      plan.checks.push_back(view + ": " + why);
      if (first_failure.empty()) first_failure = why + " (" + view + ")";
      continue;
    }
    plan.feasible = true;
    plan.T_B_C = T_B_C;
    plan.T_B_T = T_B_T;
    plan.q = *q;
    plan.pan_deg = pan;
    plan.tilt_deg = tilt;
    plan.checks.push_back(view +
                          ": IK, joint limits, wrist and elbow, collisions at the pose "
                          "and on the joint move: ok");
    return plan;
  }
  plan.failure = o.pan_tilt_deg.empty() ? "no views to try"
                                        : "no view of the front is feasible: " + first_failure;
  return plan;
}

}  // namespace drawerbench::planning
