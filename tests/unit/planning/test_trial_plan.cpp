// The trial planner: grasp, waypoints and feasibility checks on a drawer in front of a UR5.
#include <gtest/gtest.h>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/planning/tcp_to_gripper.hpp"
#include "core/planning/trial_plan.hpp"

namespace drawerbench::planning {
namespace {

// A drawer front facing the robot: x_A = -y_B (into the cabinet), z_A up, centre at `centre`.
TrialPlanInput drawer_at(const Eigen::Vector3d& centre) {
  TrialPlanInput in;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = Eigen::Vector3d(1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, 0, 1);
  in.T_C_A.linear() = R;
  in.T_C_A.translation() = centre;  // capture pose and hand-eye are identities: C = B
  in.width_m = 0.5;
  in.height_m = 0.2;
  in.handle_C = centre + R * Eigen::Vector3d(-0.035, 0.0, 0.0);
  in.largest_opening_seen_m = 0.25;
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

TEST(TrialPlan, AReachableDrawerGivesAConsistentPlan) {
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  const TrialPlanInput in = drawer_at(Eigen::Vector3d(0.35, -0.62, 0.3));
  const TrialPlan plan = plan_trial(ur5, in, options(), kHome);
  ASSERT_TRUE(plan.feasible) << plan.failed_pose << ": " << plan.failure;
  EXPECT_NEAR(plan.opening_m, 0.22, 1e-12);  // 0.25 seen - 3 cm margin
  ASSERT_EQ(plan.opening.size(), 5U);        // 0.22 m in steps of at most 5 cm
  EXPECT_NEAR(plan.step_m, 0.044, 1e-12);
  ASSERT_EQ(plan.closing.size(), plan.opening.size());
  // Every pose's joints reproduce it; the gripper sits at the handle when grasping.
  std::vector<PlannedPose> all = {plan.pregrasp, plan.grasp};
  all.insert(all.end(), plan.opening.begin(), plan.opening.end());
  all.insert(all.end(), plan.closing.begin(), plan.closing.end());
  all.push_back(plan.retreat);
  for (const auto& p : all) {
    const Eigen::Isometry3d fk = kinematics::forward_kinematics(ur5, p.q);
    EXPECT_LT((fk.translation() - p.T_B_T.translation()).norm(), 1e-6) << p.name;
    EXPECT_GT(std::abs(std::sin(p.q[4])), 0.1) << p.name;
  }
  const Eigen::Vector3d fingers = plan.grasp.T_B_T * in.T_T_G.translation();
  EXPECT_LT((fingers - *in.handle_C).norm(), 1e-9);
  // Opening moves straight out of the cabinet (+y_B), step by step, and closing comes back.
  for (std::size_t k = 0; k < plan.opening.size(); ++k) {
    const Eigen::Vector3d d = plan.opening[k].T_B_T.translation() - plan.grasp.T_B_T.translation();
    EXPECT_NEAR(d.y(), plan.step_m * (k + 1.0), 1e-9);
    EXPECT_NEAR(d.x(), 0.0, 1e-9);
    EXPECT_NEAR(d.z(), 0.0, 1e-9);
  }
  EXPECT_TRUE(plan.closing.back().T_B_T.isApprox(plan.grasp.T_B_T, 1e-12));
  EXPECT_NEAR((plan.pregrasp.T_B_T.translation() - plan.grasp.T_B_T.translation()).y(), 0.10, 1e-9);
}

TEST(TrialPlan, InfeasiblePlansSayWhyAndWhere) {
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  const TrialPlan far =
      plan_trial(ur5, drawer_at(Eigen::Vector3d(0.35, -1.6, 0.3)), options(), kHome);
  EXPECT_FALSE(far.feasible);
  EXPECT_NE(far.failure.find("reach"), std::string::npos) << far.failure;
  EXPECT_EQ(far.failed_pose, "grasp");

  // A table whose top is where the gripper must go.
  TrialPlanOptions with_table = options();
  kinematics::ObstacleBox table;
  table.name = "the table";
  table.pose = Eigen::Isometry3d(Eigen::Translation3d(0.35, -0.35, 0.15));
  table.size = Eigen::Vector3d(1.0, 0.5, 0.3);
  with_table.extra_obstacles.push_back(table);
  const TrialPlan blocked =
      plan_trial(ur5, drawer_at(Eigen::Vector3d(0.35, -0.62, 0.3)), with_table, kHome);
  EXPECT_FALSE(blocked.feasible);
  EXPECT_NE(blocked.failure.find("the table"), std::string::npos) << blocked.failure;

  // The demonstration barely opened the drawer.
  TrialPlanInput small = drawer_at(Eigen::Vector3d(0.35, -0.62, 0.3));
  small.largest_opening_seen_m = 0.06;
  const TrialPlan short_plan = plan_trial(ur5, small, options(), kHome);
  EXPECT_FALSE(short_plan.feasible);
  EXPECT_NE(short_plan.failure.find("below"), std::string::npos) << short_plan.failure;
  TrialPlanOptions explicit_length = options();
  explicit_length.opening_m = 0.1;
  EXPECT_TRUE(plan_trial(ur5, small, explicit_length, kHome).feasible);

  // A handle far in front of the front is not a handle.
  TrialPlanInput odd = drawer_at(Eigen::Vector3d(0.35, -0.62, 0.3));
  odd.handle_C = Eigen::Vector3d(0.35, -0.3, 0.3);
  EXPECT_NE(plan_trial(ur5, odd, options(), kHome).failure.find("in front of the front face"),
            std::string::npos);

  TrialPlanInput bad = drawer_at(Eigen::Vector3d(0.35, -0.62, 0.3));
  bad.width_m = std::nan("");
  EXPECT_THROW(plan_trial(ur5, bad, options(), kHome), std::invalid_argument);
}

TEST(TrialPlan, WaypointsMustStayInReachAsFarAsForceModeYieldsAcrossThePath) {
  // Force mode is compliant across the path (sideways for a drawer, radially and along the
  // hinge for a door): the TCP may follow the real part a few centimetres off the planned
  // waypoint, and a compliant pose out of reach is a protective stop. Each opening and closing
  // waypoint's pose shifted by the margin along the TCP's x and y must have an IK solution.
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  // A drawer the arm reaches comfortably: the default margin (1.5 cm) is no obstacle.
  const TrialPlanInput in = drawer_at(Eigen::Vector3d(0.35, -0.62, 0.3));
  EXPECT_TRUE(plan_trial(ur5, in, options(), kHome).feasible);
  // A margin no arm gives along the whole path (40 cm to the side of a waypoint) refuses the
  // first waypoint where it cannot, saying so.
  TrialPlanOptions wide = options();
  wide.compliance_margin_m = 0.4;
  wide.closed_compliance_margin_m = 0.4;
  const TrialPlan p = plan_trial(ur5, in, wide, kHome);
  EXPECT_FALSE(p.feasible);
  EXPECT_EQ(p.failed_pose.rfind("open ", 0), 0U) << p.failed_pose;
  EXPECT_NE(p.failure.find("out of the robot's reach 40.0 cm across the path"), std::string::npos)
      << p.failure;
  // Without the margin the same plan passes.
  TrialPlanOptions none = options();
  none.compliance_margin_m = 0.0;
  EXPECT_TRUE(plan_trial(ur5, in, none, kHome).feasible);

  // The part leads the TCP off the planned path by how far its real path strays from the
  // planned one, which grows with the opening: at the closed drawer (the last closing pose, the
  // grasp) only the lag and the grasp's own error, 5 mm. A drawer whose closed front is at the
  // edge of the reach, where the full 1.5 cm at every waypoint would refuse it there, can be
  // opened and closed.
  TrialPlanOptions flat = options();
  flat.closed_compliance_margin_m = flat.compliance_margin_m;
  bool edge_found = false;
  for (double y = -0.70; y > -1.2 && !edge_found; y -= 0.005) {
    const TrialPlanInput far = drawer_at(Eigen::Vector3d(0.35, y, 0.3));
    const TrialPlan f = plan_trial(ur5, far, flat, kHome);
    if (f.feasible) continue;
    edge_found = true;
    EXPECT_EQ(f.failed_pose, "close 5") << "y = " << y << ": " << f.failure;
    EXPECT_NE(f.failure.find("1.5 cm across the path"), std::string::npos) << f.failure;
    const TrialPlan scaled = plan_trial(ur5, far, options(), kHome);
    EXPECT_TRUE(scaled.feasible) << "y = " << y << ": " << scaled.failed_pose << ": "
                                 << scaled.failure;
    // A little further the closed drawer is out of reach by even 5 mm: refused, and said.
    bool refused = false;
    for (double y2 = y; y2 > y - 0.1 && !refused; y2 -= 0.002) {
      const TrialPlan s =
          plan_trial(ur5, drawer_at(Eigen::Vector3d(0.35, y2, 0.3)), options(), kHome);
      if (s.feasible) continue;
      refused = true;
      EXPECT_NE(s.failure.find("out of the robot's reach"), std::string::npos) << s.failure;
    }
    EXPECT_TRUE(refused);
  }
  EXPECT_TRUE(edge_found);
}

TEST(TrialPlan, AVerticalHandleTurnsTheGraspAboutTheApproachAxis) {
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  TrialPlanOptions o = options();
  const TrialPlanInput in = drawer_at(Eigen::Vector3d(0.35, -0.62, 0.3));
  const TrialPlan h = plan_trial(ur5, in, o, kHome);
  o.handle = HandleOrientation::kVertical;
  const TrialPlan v = plan_trial(ur5, in, o, kHome);
  ASSERT_TRUE(h.feasible && v.feasible) << v.failure;
  const Eigen::Matrix3d R_G_h = h.T_A_G.linear(), R_G_v = v.T_A_G.linear();
  EXPECT_TRUE(R_G_h.col(2).isApprox(R_G_v.col(2)));                   // same approach
  EXPECT_NEAR(std::abs(R_G_h.col(0).dot(R_G_v.col(0))), 0.0, 1e-12);  // fingers turned 90 degrees
}

}  // namespace
}  // namespace drawerbench::planning
