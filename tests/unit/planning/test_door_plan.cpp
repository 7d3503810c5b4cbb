// The door planner: the grasp at the handle, the arc about the hinge and its feasibility checks.
#include <gtest/gtest.h>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/planning/tcp_to_gripper.hpp"
#include "core/planning/trial_plan.hpp"

namespace drawerbench::planning {
namespace {

// A door facing the robot (x_A = -y_B into the cabinet, z_A up, y_A = +x_B), its outer face
// centred at `centre`, hinged on the +y_A edge, a bar handle 6 cm from the free edge standing
// 3.5 cm out; capture pose and hand-eye are identities (C = B).
TrialPlanInput door_at(const Eigen::Vector3d& centre, double width = 0.40) {
  TrialPlanInput in;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = Eigen::Vector3d(1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, 0, 1);
  in.T_C_A.linear() = R;
  in.T_C_A.translation() = centre;
  in.width_m = width;
  in.height_m = 0.45;
  in.handle_C = centre + R * Eigen::Vector3d(-0.035, -(width / 2.0 - 0.06), 0.0);
  in.hinge_point_C = centre + R * Eigen::Vector3d(0.0, width / 2.0, 0.1);
  in.hinge_axis_C = Eigen::Vector3d(0, 0, -1);  // either sign: the planner picks the opening one
  in.largest_angle_seen_rad = 70.0 * M_PI / 180.0;
  in.T_T_G =
      tcp_to_gripper_from_tcp_rpy({M_PI / 2, M_PI / 4, 0.0}, thesis_R_B_G(), 0.28).isometry();
  return in;
}

TrialPlanOptions options() {
  TrialPlanOptions o;
  o.body_spheres = thesis_body_spheres(Eigen::Isometry3d(Eigen::Translation3d(-0.06, 0.06, 0.06)));
  o.fingertip_spheres = thesis_fingertip_spheres();
  return o;
}

const kinematics::Joints kHome{-1.5708, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
const Eigen::Vector3d kCentre(-0.45, -0.60, 0.30);
constexpr double kDeg = M_PI / 180.0;

// Distance of a point from the line through p along a.
double from_line(const Eigen::Vector3d& x, const Eigen::Vector3d& p, const Eigen::Vector3d& a) {
  const Eigen::Vector3d d = x - p;
  return (d - a.normalized() * a.normalized().dot(d)).norm();
}

TEST(DoorPlan, TheGripperFollowsTheArcAboutTheHingeAndTurnsWithTheDoor) {
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  const TrialPlanInput in = door_at(kCentre);
  const TrialPlan plan = plan_door_trial(ur5, in, options(), kHome);
  ASSERT_TRUE(plan.feasible) << plan.failed_pose << ": " << plan.failure;
  ASSERT_TRUE(plan.door.has_value());
  const DoorHinge& h = *plan.door;
  // 70 degrees seen, capped at 60; steps of at most 5 degrees.
  EXPECT_NEAR(plan.opening_rad, 60.0 * kDeg, 1e-12);
  ASSERT_EQ(plan.opening.size(), 12U);
  EXPECT_NEAR(plan.step_rad, 5.0 * kDeg, 1e-12);
  ASSERT_EQ(plan.closing.size(), plan.opening.size());
  // The hinge as given; the axis signed so that opening swings the handle out (+y_B).
  EXPECT_LT(from_line(*in.hinge_point_C, h.point_B, h.axis_B), 1e-9);
  EXPECT_NEAR(std::abs(h.axis_B.z()), 1.0, 1e-12);
  const Eigen::Vector3d handle = *in.handle_C;
  const double radius = from_line(handle, h.point_B, h.axis_B);
  EXPECT_NEAR(h.handle_radius_m, radius, 1e-9);
  EXPECT_NEAR(radius, std::hypot(0.34, 0.035), 1e-9);
  EXPECT_NEAR(plan.opening_m, radius * plan.opening_rad, 1e-9);

  const Eigen::Vector3d g0 = plan.grasp.T_B_T * in.T_T_G.translation();
  EXPECT_LT((g0 - handle).norm(), 1e-9);
  Eigen::Vector3d previous = g0;
  for (std::size_t k = 0; k < plan.opening.size(); ++k) {
    const PlannedPose& w = plan.opening[k];
    const double angle = plan.step_rad * static_cast<double>(k + 1);
    EXPECT_NEAR(w.angle_rad, angle, 1e-12) << w.name;
    EXPECT_LE(w.angle_rad - (k == 0 ? 0.0 : plan.opening[k - 1].angle_rad), 5.0 * kDeg + 1e-12);
    // The grasp point stays on the circle about the hinge at the handle's radius and height.
    const Eigen::Vector3d g = w.T_B_T * in.T_T_G.translation();
    EXPECT_NEAR(from_line(g, h.point_B, h.axis_B), radius, 1e-9) << w.name;
    EXPECT_NEAR(g.z(), handle.z(), 1e-9) << w.name;
    // ... moving out of the cabinet (towards +y_B) as it opens.
    EXPECT_GT(g.y(), previous.y()) << w.name;
    previous = g;
    // The gripper turns with the door: its rotation from the grasp is `angle` about the hinge,
    // so the approach axis stays on the turned door's normal.
    const Eigen::AngleAxisd turn(w.T_B_T.linear() * plan.grasp.T_B_T.linear().transpose());
    EXPECT_NEAR(turn.angle(), angle, 1e-9) << w.name;
    EXPECT_NEAR(turn.axis().dot(h.axis_B), 1.0, 1e-9) << w.name;
    EXPECT_NEAR(door_angle_from_tcp(h, plan.grasp.T_B_T, w.T_B_T), angle, 1e-9) << w.name;
    const Eigen::Vector3d approach = (w.T_B_T * in.T_T_G).linear().col(2);
    const Eigen::Vector3d normal = Eigen::AngleAxisd(angle, h.axis_B) * in.T_C_A.linear().col(0);
    EXPECT_NEAR(approach.dot(normal), 1.0, 1e-9) << w.name;
    // Every pose's joints reproduce it, away from the wrist singularity.
    const Eigen::Isometry3d fk = kinematics::forward_kinematics(ur5, w.q);
    EXPECT_LT((fk.translation() - w.T_B_T.translation()).norm(), 1e-6) << w.name;
    EXPECT_GT(std::abs(std::sin(w.q[4])), 0.1) << w.name;
  }
  // The force frame at the grasp point: x along the arc's normal direction (into the cabinet at
  // the closed door), y radial, z along the hinge; turned with the door.
  const Eigen::Vector3d radial = (g0 - h.point_B) - h.axis_B * h.axis_B.dot(g0 - h.point_B);
  EXPECT_NEAR(std::abs(h.T_B_D0.linear().col(1).dot(radial.normalized())), 1.0, 1e-9);
  EXPECT_GT(h.T_B_D0.linear().col(0).dot(in.T_C_A.linear().col(0)), 0.99);
  EXPECT_NEAR(h.T_B_D0.linear().col(2).z(), 1.0, 1e-12);
  const Eigen::Isometry3d D30 = door_task_frame(h, 30.0 * kDeg);
  EXPECT_TRUE(D30.linear().isApprox(
      Eigen::AngleAxisd(30.0 * kDeg, h.axis_B).toRotationMatrix() * h.T_B_D0.linear(), 1e-12));
  // Closing comes back along the same arc to the grasp pose; the retreat backs off from it.
  for (std::size_t k = 0; k + 1 < plan.closing.size(); ++k) {
    EXPECT_TRUE(
        plan.closing[k].T_B_T.isApprox(plan.opening[plan.opening.size() - 2 - k].T_B_T, 1e-12))
        << plan.closing[k].name;
  }
  EXPECT_TRUE(plan.closing.back().T_B_T.isApprox(plan.grasp.T_B_T, 1e-12));
  EXPECT_NEAR(plan.closing.back().angle_rad, 0.0, 1e-12);
  EXPECT_NEAR((plan.retreat.T_B_T.translation() - plan.grasp.T_B_T.translation()).y(), 0.15, 1e-9);
  EXPECT_NEAR((plan.pregrasp.T_B_T.translation() - plan.grasp.T_B_T.translation()).y(), 0.10, 1e-9);
}

TEST(DoorPlan, TheOpeningAngleComesFromTheDemonstrationOrTheOptions) {
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  TrialPlanInput in = door_at(kCentre);
  in.largest_angle_seen_rad = 42.0 * kDeg;
  const TrialPlan seen = plan_door_trial(ur5, in, options(), kHome);
  ASSERT_TRUE(seen.feasible) << seen.failure;
  EXPECT_NEAR(seen.opening_rad, 37.0 * kDeg, 1e-12);  // minus the 5 degree margin
  EXPECT_EQ(seen.opening.size(), 8U);                 // 37 degrees in steps of at most 5
  EXPECT_LE(seen.step_rad, 5.0 * kDeg);
  TrialPlanOptions o = options();
  o.door_opening_rad = 20.0 * kDeg;
  o.door_step_rad = 10.0 * kDeg;
  const TrialPlan given = plan_door_trial(ur5, in, o, kHome);
  ASSERT_TRUE(given.feasible) << given.failure;
  EXPECT_NEAR(given.opening_rad, 20.0 * kDeg, 1e-12);
  EXPECT_EQ(given.opening.size(), 2U);
  in.largest_angle_seen_rad = 12.0 * kDeg;
  const TrialPlan small = plan_door_trial(ur5, in, options(), kHome);
  EXPECT_FALSE(small.feasible);
  EXPECT_EQ(small.failed_pose, "opening");
  EXPECT_NE(small.failure.find("below"), std::string::npos) << small.failure;
}

TEST(DoorPlan, InfeasibleDoorsSayWhyAndWhere) {
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  const TrialPlan far =
      plan_door_trial(ur5, door_at(Eigen::Vector3d(0.3, -1.6, 0.3)), options(), kHome);
  EXPECT_FALSE(far.feasible);
  EXPECT_NE(far.failure.find("reach"), std::string::npos) << far.failure;
  EXPECT_EQ(far.failed_pose, "grasp");

  // A small post where the gripper passes at 50 degrees: with the angle given, the plan fails at
  // an opening waypoint (or the path to it), naming the post; with the default angle the door
  // is opened only as far as the last waypoint before it, and the checks say so.
  const TrialPlanInput in = door_at(kCentre);
  const TrialPlan free_plan = plan_door_trial(ur5, in, options(), kHome);
  ASSERT_TRUE(free_plan.feasible) << free_plan.failure;
  // Where the gripper's body is at 50 degrees.
  const Eigen::Vector3d at50 = free_plan.opening[9].T_B_T * Eigen::Vector3d(0.0, 0.0, 0.19);
  TrialPlanOptions with_post = options();
  kinematics::ObstacleBox post;
  post.name = "the post";
  post.pose = Eigen::Isometry3d(Eigen::Translation3d(at50));
  post.size = Eigen::Vector3d(0.03, 0.03, 0.03);
  with_post.extra_obstacles.push_back(post);
  with_post.door_opening_rad = 60.0 * kDeg;
  const kinematics::Joints start = free_plan.pregrasp.q;  // the robot waits at the pre-grasp
  const TrialPlan blocked = plan_door_trial(ur5, in, with_post, start);
  EXPECT_FALSE(blocked.feasible);
  EXPECT_NE(blocked.failure.find("the post"), std::string::npos) << blocked.failure;
  EXPECT_NE(blocked.failed_pose.find("open "), std::string::npos) << blocked.failed_pose;
  with_post.door_opening_rad.reset();
  const TrialPlan shorter = plan_door_trial(ur5, in, with_post, start);
  ASSERT_TRUE(shorter.feasible) << shorter.failed_pose << ": " << shorter.failure;
  EXPECT_LT(shorter.opening_rad, 50.0 * kDeg);
  EXPECT_GE(shorter.opening_rad, 15.0 * kDeg);
  EXPECT_NE(shorter.checks.back().find("opening limited"), std::string::npos);
  EXPECT_NE(shorter.checks.back().find("the post"), std::string::npos) << shorter.checks.back();
  with_post.door_open_as_far_as_feasible = false;
  EXPECT_FALSE(plan_door_trial(ur5, in, with_post, start).feasible);

  // A hinge across the door's plane, or through the handle, cannot be turned about.
  TrialPlanInput tilted = door_at(kCentre);
  tilted.hinge_axis_C = Eigen::Vector3d(0, 1, 1);
  const TrialPlan t = plan_door_trial(ur5, tilted, options(), kHome);
  EXPECT_FALSE(t.feasible);
  EXPECT_EQ(t.failed_pose, "hinge");
  TrialPlanInput at_hinge = door_at(kCentre);
  at_hinge.hinge_point_C = *at_hinge.handle_C + Eigen::Vector3d(0.03, 0.0, 0.0);
  const TrialPlan ah = plan_door_trial(ur5, at_hinge, options(), kHome);
  EXPECT_FALSE(ah.feasible);
  EXPECT_NE(ah.failure.find("from the hinge"), std::string::npos) << ah.failure;

  TrialPlanInput no_hinge = door_at(kCentre);
  no_hinge.hinge_axis_C.reset();
  EXPECT_THROW(plan_door_trial(ur5, no_hinge, options(), kHome), std::invalid_argument);
}

TEST(DoorPlan, TheComplianceMarginGrowsWithTheDoorsAngle) {
  // Force mode lets the TCP follow the real hinge, a few centimetres off the detected one: it
  // strays from the planned arc by about the hinge's error times the angle (3 cm per radian),
  // from 5 mm at the closed door (the last closing pose, the grasp), at most 3 cm. A door whose
  // closed grasp lies at the edge of the reach, where a flat 3 cm at every waypoint refuses it,
  // can be opened and closed.
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  TrialPlanOptions flat = options();
  flat.closed_compliance_margin_m = flat.door_compliance_margin_m;
  flat.door_compliance_margin_per_rad = 0.0;
  bool edge_found = false;
  for (double y = -0.60; y > -1.2 && !edge_found; y -= 0.005) {
    const TrialPlanInput in = door_at(Eigen::Vector3d(kCentre.x(), y, kCentre.z()));
    const TrialPlan f = plan_door_trial(ur5, in, flat, kHome);
    if (f.feasible) continue;
    edge_found = true;
    EXPECT_NE(f.failure.find("3.0 cm across the path"), std::string::npos)
        << "y = " << y << ": " << f.failed_pose << ": " << f.failure;
    const TrialPlan scaled = plan_door_trial(ur5, in, options(), kHome);
    EXPECT_TRUE(scaled.feasible) << "y = " << y << ": " << scaled.failed_pose << ": "
                                 << scaled.failure;
  }
  EXPECT_TRUE(edge_found);
}
}  // namespace
}  // namespace drawerbench::planning
