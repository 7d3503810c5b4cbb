// The second look's viewpoint: the camera straight in front of a front, whole in the image, and
// only where the robot can get it safely.
#include <gtest/gtest.h>

#include <cmath>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/planning/trial_plan.hpp"
#include "core/planning/viewpoint.hpp"

namespace drawerbench::planning {
namespace {

const kinematics::Joints kHome{-1.5708, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};

// A front facing the robot: x_A = -y_B (into the cabinet), y_A = x_B, z_A up.
ViewpointRequest front_at(const Eigen::Vector3d& centre, double w = 0.5, double h = 0.2) {
  ViewpointRequest r;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = Eigen::Vector3d(1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, 0, 1);
  r.T_B_A.linear() = R;
  r.T_B_A.translation() = centre;
  r.width_m = w;
  r.height_m = h;
  r.travel_m = 0.25;
  // The thesis's camera: beside the flange, looking along the tool's z.
  r.T_T_C = Eigen::Translation3d(-0.06, 0.06, 0.06) * Eigen::Isometry3d::Identity();
  return r;
}

// Pixel of a base-frame point seen from T_B_C (640x480 L515 pinhole).
Eigen::Vector2d project(const ViewpointRequest& r, const Eigen::Isometry3d& T_B_C,
                        const Eigen::Vector3d& p_B) {
  const Eigen::Vector3d p = T_B_C.inverse() * p_B;
  return {r.fx * p.x() / p.z() + r.image_width / 2.0, r.fy * p.y() / p.z() + r.image_height / 2.0};
}

TEST(Viewpoint, PutsTheCameraStraightInFrontWithTheWholeFrontInView) {
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  const ViewpointRequest r = front_at(Eigen::Vector3d(0.3, -1.0, 0.35));
  const ViewpointPlan v = plan_viewpoint(ur5, r, {}, kHome);
  ASSERT_TRUE(v.feasible) << v.failure;
  EXPECT_EQ(v.pan_deg, 0.0);
  EXPECT_EQ(v.tilt_deg, 0.0);
  // The robot's joints put the camera there, looking along x_A with the front's up as the
  // image's up, on the normal through the centre.
  const Eigen::Isometry3d cam = kinematics::forward_kinematics(ur5, v.q) * r.T_T_C;
  EXPECT_LT((cam.translation() - v.T_B_C.translation()).norm(), 1e-6);
  EXPECT_GT(cam.linear().col(2).dot(Eigen::Vector3d(0, -1, 0)), 0.9999);
  EXPECT_GT((-cam.linear().col(1)).dot(Eigen::Vector3d::UnitZ()), 0.9999);
  // 0.5 m spans 60 % of 640 px at fx 606.77 from 0.79 m (a 25 cm drawer wants only 0.55).
  EXPECT_NEAR(v.distance_m, 0.5 * 606.77 / (0.6 * 640), 1e-9);
  EXPECT_NEAR(cam.translation().y(), -1.0 + v.distance_m, 1e-6);
  EXPECT_NEAR(cam.translation().x(), 0.3, 1e-6);
  EXPECT_NEAR(cam.translation().z(), 0.35, 1e-6);
  // The whole front in the image with room around it (60 % of the width at most).
  for (const double sy : {-0.25, 0.25}) {
    for (const double sz : {-0.1, 0.1}) {
      const Eigen::Vector2d px = project(r, cam, r.T_B_A * Eigen::Vector3d(0, sy, sz));
      EXPECT_GT(px.x(), 0.19 * r.image_width) << px.transpose();
      EXPECT_LT(px.x(), 0.81 * r.image_width) << px.transpose();
      EXPECT_GT(px.y(), 0.0);
      EXPECT_LT(px.y(), r.image_height);
    }
  }
  EXPECT_FALSE(v.checks.empty());
}

TEST(Viewpoint, BacksOffForAWideFrontAndADoorsSwing) {
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  ViewpointRequest wide = front_at(Eigen::Vector3d(0.3, -1.25, 0.35), 0.8, 0.3);
  const ViewpointPlan w = plan_viewpoint(ur5, wide, {}, kHome);
  ASSERT_TRUE(w.feasible) << w.failure;
  // 0.8 m must span at most 60 % of 640 px at fx 606.77: 1.26 m, limited to 1.1.
  EXPECT_NEAR(w.distance_m, 1.1, 1e-9);
  ViewpointRequest door = front_at(Eigen::Vector3d(0.3, -1.1, 0.35), 0.45, 0.3);
  door.door = true;
  const ViewpointPlan d = plan_viewpoint(ur5, door, {}, kHome);
  ASSERT_TRUE(d.feasible) << d.failure;
  EXPECT_NEAR(d.distance_m, 0.75, 1e-9);  // its panel swings 0.45 m out; 0.3 m more
}

TEST(Viewpoint, TurnsAsideWhenTheStraightViewIsBlockedAndRefusesWhenNothingIsFeasible) {
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  const ViewpointRequest r = front_at(Eigen::Vector3d(0.3, -1.0, 0.35));
  ViewpointOptions o;
  // A post just where the straight view puts the camera.
  kinematics::ObstacleBox post;
  post.name = "a post";
  post.pose = Eigen::Translation3d(0.3, -0.21, 0.35) * Eigen::Isometry3d::Identity();
  post.size = Eigen::Vector3d(0.08, 0.08, 0.08);
  o.extra_obstacles = {post};
  const ViewpointPlan aside = plan_viewpoint(ur5, r, o, kHome);
  ASSERT_TRUE(aside.feasible) << aside.failure;
  EXPECT_TRUE(aside.pan_deg != 0.0 || aside.tilt_deg != 0.0);
  ASSERT_GE(aside.checks.size(), 3U);
  EXPECT_NE(aside.checks[1].find("a post"), std::string::npos) << aside.checks[1];
  // The camera still looks at the centre.
  const Eigen::Vector3d to_centre = r.T_B_A.translation() - aside.T_B_C.translation();
  EXPECT_NEAR(to_centre.norm(), aside.distance_m, 1e-9);
  EXPECT_GT(aside.T_B_C.linear().col(2).dot(to_centre.normalized()), 0.9999);

  // Out of reach: every view refused, the straight view's reason first.
  const ViewpointPlan far =
      plan_viewpoint(ur5, front_at(Eigen::Vector3d(0.3, -2.6, 0.35)), {}, kHome);
  EXPECT_FALSE(far.feasible);
  EXPECT_NE(far.failure.find("out of the robot's reach (view pan 0 deg, tilt 0 deg)"),
            std::string::npos)
      << far.failure;
  // A wall between the robot and every view: the joint move or the pose runs into it.
  ViewpointOptions walled;
  kinematics::ObstacleBox wall;
  wall.name = "a wall";
  wall.pose = Eigen::Translation3d(0.3, -0.3, 0.4) * Eigen::Isometry3d::Identity();
  wall.size = Eigen::Vector3d(3.0, 0.05, 3.0);
  walled.extra_obstacles = {wall};
  const ViewpointPlan blocked = plan_viewpoint(ur5, r, walled, kHome);
  EXPECT_FALSE(blocked.feasible);
  EXPECT_NE(blocked.failure.find("a wall"), std::string::npos) << blocked.failure;
}

TEST(Viewpoint, RejectsNonFiniteOrImplausibleInput) {
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  ViewpointRequest r = front_at(Eigen::Vector3d(0.3, -1.0, 0.35));
  r.T_B_A.translation().x() = std::nan("");
  EXPECT_THROW(plan_viewpoint(ur5, r, {}, kHome), std::invalid_argument);
  r = front_at(Eigen::Vector3d(0.3, -1.0, 0.35), 0.0, 0.2);
  try {
    plan_viewpoint(ur5, r, {}, kHome);
    FAIL() << "a zero width was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0.000 m"), std::string::npos) << e.what();
  }
  r = front_at(Eigen::Vector3d(0.3, -1.0, 0.35));
  r.fx = 0.0;
  EXPECT_THROW(plan_viewpoint(ur5, r, {}, kHome), std::invalid_argument);
}

}  // namespace
}  // namespace drawerbench::planning
