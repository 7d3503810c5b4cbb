#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "core/calibration/calibration_file.hpp"
#include "core/kinematics/robot_model.hpp"
#include "core/planning/trial_plan.hpp"
#include "core/vision/detector.hpp"

namespace drawerbench::workflow {

// A plan request: the detected model, the calibration, where the demonstration was captured
// from and where the robot is now.
struct TrialPlanRequest {
  const vision::DetectionResult* model = nullptr;
  const calibration::CalibrationFile* calibration = nullptr;  // null: none
  Eigen::Isometry3d capture_T_B_T = Eigen::Isometry3d::Identity();
  std::optional<kinematics::Joints> q_now;  // default: IK of the capture pose near home
  planning::TrialPlanOptions options;       // tool spheres are filled from the calibration
  calibration::QualityThresholds quality;
  double min_confidence = 0.5;  // the detector's; below it the model is not planned on
};

// Refuses to plan, with an InputError that says why, when there is no calibration or its
// quality is below the thresholds (every reason listed), when the model is "unknown" or a door
// without a hinge, or the detector's confidence is below min_confidence; otherwise the
// planner's result (plan_trial for a drawer, plan_door_trial for a door; it may be infeasible,
// with the reason and the pose).
planning::TrialPlan plan_from_model(const kinematics::RobotModel& robot,
                                    const TrialPlanRequest& request,
                                    const std::string& model_source,
                                    const std::string& calibration_source);

}  // namespace drawerbench::workflow
