#include "core/workflow/trial_setup.hpp"

#include <algorithm>

#include "core/common/input_error.hpp"
#include "core/kinematics/inverse_kinematics.hpp"

namespace drawerbench::workflow {

planning::TrialPlan plan_from_model(const kinematics::RobotModel& robot, const TrialPlanRequest& r,
                                    const std::string& model_source,
                                    const std::string& calibration_source) {
  const auto problems = calibration::calibration_problems(r.calibration, r.quality);
  if (!problems.empty()) {
    std::string text = "the calibration cannot be used for planning:";
    for (const auto& p : problems) text += "\n  - " + p;
    throw InputError(calibration_source, "", text, "calibrate again (drawerctl calibrate ...)");
  }
  if (r.model == nullptr)
    throw InputError(model_source, "", "no model", "run drawerctl detect first");
  const vision::DetectionResult& m = *r.model;
  const bool door = m.cls == vision::ArticulationClass::kDoor;
  if (m.cls == vision::ArticulationClass::kUnknown) {
    throw InputError(model_source, "class",
                     "the detector found no drawer or door (" + m.reason + ")",
                     "record the demonstration again with the drawer or door in full view");
  }
  if (door && (!m.hinge_point_C || !m.hinge_axis_C)) {
    throw InputError(model_source, "hinge_point_C",
                     "the door model has no hinge: the opening arc cannot be planned",
                     "detect again (drawerctl detect) with the whole door in view");
  }
  if (m.confidence < r.min_confidence) {
    throw InputError(model_source, "confidence",
                     std::string("the detector is not sure of this ") + (door ? "door" : "drawer") +
                         " (confidence " + std::to_string(m.confidence).substr(0, 4) + ", below " +
                         std::to_string(r.min_confidence).substr(0, 4) + "): " + m.reason,
                     "record the demonstration again from where the whole front is in view");
  }
  planning::TrialPlanInput in;
  in.T_C_A = Eigen::Isometry3d(m.T_C_A);
  in.width_m = m.width_m;
  in.height_m = m.height_m;
  in.handle_C = m.handle_C;
  for (double s : m.states_m) in.largest_opening_seen_m = std::max(in.largest_opening_seen_m, s);
  for (double s : m.states_rad) in.largest_angle_seen_rad = std::max(in.largest_angle_seen_rad, s);
  in.hinge_point_C = m.hinge_point_C;
  in.hinge_axis_C = m.hinge_axis_C;
  in.T_T_C = r.calibration->hand_eye->T_T_C;
  in.T_T_G = r.calibration->tcp_to_gripper->T_T_G;
  in.capture_T_B_T = r.capture_T_B_T;
  planning::TrialPlanOptions o = r.options;
  if (o.body_spheres.empty()) o.body_spheres = planning::thesis_body_spheres(in.T_T_C);
  if (o.fingertip_spheres.empty()) {
    // Fingertips where the gripper frame is (T_T_G's origin), a little short of it.
    const Eigen::Vector3d tip = in.T_T_G.translation();
    o.fingertip_spheres = {
        {tip * (std::max(0.0, tip.norm() - 0.03) / std::max(1e-9, tip.norm())), 0.035}};
  }
  kinematics::Joints q{0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
  if (r.q_now) {
    q = *r.q_now;
  } else if (const auto near = kinematics::inverse_kinematics_near(robot, r.capture_T_B_T, q)) {
    q = *near;
  }
  return door ? planning::plan_door_trial(robot, in, o, q) : planning::plan_trial(robot, in, o, q);
}

}  // namespace drawerbench::workflow
