#include "core/calibration/viewpoints.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/inverse_kinematics.hpp"

namespace drawerbench::calibration {

namespace {

constexpr double kRad = M_PI / 180.0;

}  // namespace

ViewpointPlan plan_viewpoints(const kinematics::RobotModel& model,
                              const kinematics::Joints& q_start, const Eigen::Isometry3d& T_B_board,
                              const Eigen::Isometry3d& T_T_C,
                              const Eigen::Isometry3d& T_B_camera_now, const BoardConfig& board,
                              const CameraIntrinsics& k, const WorkcellModel& cell,
                              const ViewpointOptions& o) {
  ViewpointPlan plan;
  std::map<std::string, int> reasons;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d centre_board(board.width_m() / 2.0, board.height_m() / 2.0, 0.0);
  const Eigen::Vector3d centre = T_B_board * centre_board;
  // The side of the board the camera is on now.
  const double side = (T_B_board.inverse() * T_B_camera_now.translation()).z() >= 0 ? 1.0 : -1.0;
  // Roll reference: the current camera's x axis.
  const Eigen::Vector3d x_now = T_B_camera_now.linear().col(0);
  const std::vector<Eigen::Vector3d> outline = {
      Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(board.width_m(), 0, 0),
      Eigen::Vector3d(board.width_m(), board.height_m(), 0),
      Eigen::Vector3d(0, board.height_m(), 0)};
  kinematics::Joints previous = q_start;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const std::size_t max_candidates = 60 * std::max<std::size_t>(o.count, 1);
  for (std::size_t i = 0; plan.viewpoints.size() < o.count && i < max_candidates; ++i) {
    ++plan.candidates;
    // Azimuths on a golden-angle spiral cover every tilt direction evenly; tilt, distance and
    // roll are drawn.
    const double azimuth = static_cast<double>(i) * golden + unit(rng) * 0.3;
    const double tilt =
        (o.min_tilt_deg + (o.max_tilt_deg - o.min_tilt_deg) * std::sqrt(unit(rng))) * kRad;
    const double distance = o.min_distance_m + (o.max_distance_m - o.min_distance_m) * unit(rng);
    const double roll = (2.0 * unit(rng) - 1.0) * o.max_roll_deg * kRad;
    const Eigen::Vector3d dir_board(std::sin(tilt) * std::cos(azimuth),
                                    std::sin(tilt) * std::sin(azimuth), side * std::cos(tilt));
    const Eigen::Vector3d position = centre + T_B_board.linear() * dir_board * distance;
    // Look at a point near the centre so the board is not always in the image's middle.
    const Eigen::Vector3d aim =
        T_B_board * (centre_board + Eigen::Vector3d((unit(rng) - 0.5) * 0.2 * board.width_m(),
                                                    (unit(rng) - 0.5) * 0.2 * board.height_m(), 0));
    const Eigen::Vector3d z = (aim - position).normalized();
    Eigen::Vector3d x = (x_now - x_now.dot(z) * z);
    if (x.norm() < 1e-6) x = z.unitOrthogonal();
    x = Eigen::AngleAxisd(roll, z) * x.normalized();
    Eigen::Isometry3d T_B_C = Eigen::Isometry3d::Identity();
    T_B_C.linear().col(0) = x;
    T_B_C.linear().col(1) = z.cross(x);
    T_B_C.linear().col(2) = z;
    T_B_C.translation() = position;
    // The whole board must be in the image.
    bool inside = true;
    for (const auto& corner : outline) {
      const Eigen::Vector3d p = T_B_C.inverse() * (T_B_board * corner);
      if (p.z() < 0.1) {
        inside = false;
        break;
      }
      const Eigen::Vector2d uv = k.project(p);
      if (uv.x() < o.image_margin_px || uv.y() < o.image_margin_px ||
          uv.x() > k.width - 1 - o.image_margin_px || uv.y() > k.height - 1 - o.image_margin_px) {
        inside = false;
      }
    }
    if (!inside) {
      ++reasons["the board would not be fully in the image"];
      continue;
    }
    const Eigen::Isometry3d T_B_T = T_B_C * T_T_C.inverse();
    const auto q = kinematics::inverse_kinematics_near(model, T_B_T, q_start);
    if (!q) {
      ++reasons["no inverse kinematics solution within the joint limits"];
      continue;
    }
    bool far = false;
    for (std::size_t j = 0; j < 6; ++j)
      far = far || std::abs((*q)[j] - q_start[j]) > o.max_joint_step_rad;
    if (far) {
      ++reasons["the solution is on another arm branch (a joint would turn too far)"];
      continue;
    }
    std::string why = collision_reason(model, *q, cell);
    // The path from the previous viewpoint (movej interpolates in joint space).
    for (int s = 1; s < 10 && why.empty(); ++s) {
      kinematics::Joints mid{};
      for (std::size_t j = 0; j < 6; ++j) mid[j] = previous[j] + ((*q)[j] - previous[j]) * s / 10.0;
      why = collision_reason(model, mid, cell);
      if (!why.empty()) why = "on the way: " + why;
    }
    if (!why.empty()) {
      ++reasons[why];
      continue;
    }
    PlannedViewpoint v;
    v.q = *q;
    v.T_B_T = T_B_T;
    v.tilt_deg = tilt / kRad;
    v.roll_deg = roll / kRad;
    v.distance_m = distance;
    plan.viewpoints.push_back(v);
    previous = *q;
  }
  for (const auto& [reason, n] : reasons) {
    plan.rejections.push_back(std::to_string(n) + " x " + reason);
  }
  return plan;
}

}  // namespace drawerbench::calibration
