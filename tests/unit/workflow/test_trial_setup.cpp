// Planning from a model and a calibration: the quality gate and the model checks.
#include <gtest/gtest.h>

#include "core/common/input_error.hpp"
#include "core/planning/tcp_to_gripper.hpp"
#include "core/workflow/trial_setup.hpp"

namespace drawerbench::workflow {
namespace {

calibration::CalibrationFile good_calibration() {
  calibration::CalibrationFile f;
  calibration::CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 600;
  k.cx = 320;
  k.cy = 240;
  f.camera = k;
  calibration::CalibrationFile::HandEye h;  // identity hand-eye: camera = TCP
  h.reprojection_px = 0.3;
  h.samples = 15;
  f.hand_eye = h;
  f.tcp_to_gripper = calibration::CalibrationFile::TcpToGripper{
      planning::tcp_to_gripper_from_tcp_rpy({M_PI / 2, M_PI / 4, 0.0}, planning::thesis_R_B_G(),
                                            0.28)
          .isometry(),
      "measured"};
  return f;
}

vision::DetectionResult drawer_model() {
  vision::DetectionResult m;
  m.cls = vision::ArticulationClass::kDrawer;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 1>(0, 0) = Eigen::Vector3d(0, -1, 0);
  T.block<3, 1>(0, 1) = Eigen::Vector3d(1, 0, 0);
  T.block<3, 1>(0, 3) = Eigen::Vector3d(0.35, -0.62, 0.3);
  m.T_C_A = T;
  m.width_m = 0.5;
  m.height_m = 0.2;
  m.states_m = {0.0, 0.1, 0.25, 0.1, 0.0};
  m.confidence = 0.9;
  return m;
}

std::string message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(TrialSetup, PlansOnlyWithAUsableCalibrationAndADrawerOrADoor) {
  const auto& ur5 = kinematics::builtin_robot_model("ur5");
  const vision::DetectionResult model = drawer_model();
  const calibration::CalibrationFile cal = good_calibration();
  TrialPlanRequest r;
  r.model = &model;
  r.calibration = &cal;
  r.q_now = kinematics::Joints{-1.5708, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
  const planning::TrialPlan plan = plan_from_model(ur5, r, "m.json", "c.json");
  EXPECT_TRUE(plan.feasible) << plan.failure;
  EXPECT_NEAR(plan.opening_m, 0.22, 1e-12);

  TrialPlanRequest none = r;
  none.calibration = nullptr;
  EXPECT_NE(message([&] { plan_from_model(ur5, none, "m.json", "c.json"); }).find("no calibration"),
            std::string::npos);
  calibration::CalibrationFile poor = cal;
  poor.hand_eye->reprojection_px = 3.0;
  poor.tcp_to_gripper.reset();
  TrialPlanRequest bad = r;
  bad.calibration = &poor;
  const std::string m = message([&] { plan_from_model(ur5, bad, "m.json", "c.json"); });
  EXPECT_NE(m.find("c.json"), std::string::npos) << m;
  EXPECT_NE(m.find("3.000 px is above 1.000 px"), std::string::npos) << m;
  EXPECT_NE(m.find("T_T_G"), std::string::npos) << m;

  // A door without a hinge cannot be planned; with one it goes to the door planner.
  vision::DetectionResult door = model;
  door.cls = vision::ArticulationClass::kDoor;
  door.states_m.clear();
  door.states_rad = {0.0, 0.3, 0.6, 0.2, 0.0};
  TrialPlanRequest d = r;
  d.model = &door;
  const std::string no_hinge = message([&] { plan_from_model(ur5, d, "m.json", "c.json"); });
  EXPECT_NE(no_hinge.find("no hinge"), std::string::npos) << no_hinge;
  const Eigen::Matrix4d& T = door.T_C_A;
  door.hinge_point_C = Eigen::Vector3d(T.block<3, 1>(0, 3) - T.block<3, 1>(0, 1) * 0.25);
  door.hinge_axis_C = Eigen::Vector3d(0, 0, 1);
  door.handle_C = Eigen::Vector3d(T.block<3, 1>(0, 3) + T.block<3, 1>(0, 1) * 0.19 -
                                  T.block<3, 1>(0, 0) * 0.035);
  const planning::TrialPlan door_plan = plan_from_model(ur5, d, "m.json", "c.json");
  ASSERT_TRUE(door_plan.door.has_value());
  EXPECT_TRUE(door_plan.feasible) << door_plan.failed_pose << ": " << door_plan.failure;
  EXPECT_NEAR(door_plan.opening_rad, 0.6 - 5.0 * M_PI / 180.0, 1e-12);  // seen - 5 degrees
  vision::DetectionResult unsure = model;
  unsure.confidence = 0.3;
  unsure.reason = "the front runs out of the image";
  d.model = &unsure;
  const std::string u = message([&] { plan_from_model(ur5, d, "m.json", "c.json"); });
  EXPECT_NE(u.find("not sure"), std::string::npos) << u;
  EXPECT_NE(u.find("runs out of the image"), std::string::npos) << u;
  vision::DetectionResult unknown = model;
  unknown.cls = vision::ArticulationClass::kUnknown;
  unknown.reason = "nothing moved";
  d.model = &unknown;
  EXPECT_NE(message([&] { plan_from_model(ur5, d, "m.json", "c.json"); }).find("nothing moved"),
            std::string::npos);
}

}  // namespace
}  // namespace drawerbench::workflow
