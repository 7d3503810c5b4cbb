#include "core/calibration/collection.hpp"

#include <cmath>
#include <stdexcept>

#include "core/common/input_error.hpp"

namespace drawerbench::calibration {

namespace {

void check_cancel(const AutoCalibrationOptions& o) {
  if (o.cancel != nullptr && o.cancel->load()) throw std::runtime_error("calibration cancelled");
}

void say(const AutoCalibrationOptions& o, const std::string& text) {
  if (o.progress) o.progress(text);
}

}  // namespace

SampleAttempt collect_sample(CalibrationRobot& robot, CalibrationCamera& camera,
                             const BoardConfig& board, const CameraIntrinsics& intrinsics,
                             const CollectOptions& o, const std::string& name) {
  SampleAttempt a;
  a.sample.name = name;
  // Still for settle_s in a row.
  double still_for = 0.0, waited = 0.0;
  const double step = 0.02;
  while (still_for < o.settle_s) {
    if (waited > o.still_timeout_s) {
      a.reason =
          "the robot did not come to rest within " + std::to_string(o.still_timeout_s) + " s";
      return a;
    }
    const RobotReading r = robot.read();
    still_for = r.max_joint_speed < o.still_speed_rad_s ? still_for + step : 0.0;
    robot.wait(step);
    waited += step;
  }
  const RobotReading before = robot.read();
  const std::optional<GreyImage> image = camera.grab();
  const RobotReading after = robot.read();
  if (!image) {
    a.reason = "the camera delivered no image";
    return a;
  }
  a.image = image;
  if (before.max_joint_speed >= o.still_speed_rad_s ||
      after.max_joint_speed >= o.still_speed_rad_s ||
      translation_difference_m(before.T_B_T, after.T_B_T) > o.max_pose_change_m ||
      rotation_difference_deg(before.T_B_T, after.T_B_T) > o.max_pose_change_deg) {
    a.reason = "the robot moved while the image was taken";
    return a;
  }
  a.sample.T_B_T = before.T_B_T;
  a.sample.detection = detect_board(board, *image, &intrinsics, o.min_corners);
  if (!a.sample.detection.usable()) {
    a.reason = a.sample.detection.problem;
    return a;
  }
  a.accepted = true;
  return a;
}

AutoCalibrationResult auto_calibrate(CalibrationRobot& robot, CalibrationCamera& camera,
                                     const kinematics::RobotModel& model, const BoardConfig& board,
                                     const CameraIntrinsics& intrinsics,
                                     const AutoCalibrationOptions& o) {
  AutoCalibrationResult out;
  const kinematics::Joints q0 = robot.read().q;
  const auto take = [&](const std::string& name) {
    check_cancel(o);
    SampleAttempt a = collect_sample(robot, camera, board, intrinsics, o.collect, name);
    if (o.on_image && a.image) o.on_image(name, *a.image, a.sample.detection, a.accepted, a.reason);
    if (a.accepted) {
      out.samples.push_back(a.sample);
      say(o, name + ": " + std::to_string(a.sample.detection.size()) + " corners");
    } else {
      out.rejected.push_back(name + ": " + a.reason);
      say(o, name + " rejected: " + a.reason);
    }
    return a.accepted;
  };
  // 1. Bootstrap around the start pose.
  for (std::size_t i = 0; i < o.bootstrap_offsets.size() && out.samples.size() < o.samples; ++i) {
    kinematics::Joints q = q0;
    for (std::size_t j = 0; j < 6; ++j) q[j] += o.bootstrap_offsets[i][j];
    if (i > 0) {
      const std::string why = collision_reason(model, q, o.cell);
      if (!why.empty()) {
        out.rejected.push_back("bootstrap " + std::to_string(i) + ": " + why);
        continue;
      }
      if (kinematics::first_joint_outside_limits(model, q) >= 0) {
        out.rejected.push_back("bootstrap " + std::to_string(i) + ": outside the joint limits");
        continue;
      }
      check_cancel(o);
      robot.move_to(q);
    }
    out.visited.push_back(q);
    take("sample " + std::to_string(out.samples.size() + out.rejected.size()));
  }
  if (out.samples.size() < 4) {
    throw InputError("hand-eye", "start pose",
                     "only " + std::to_string(out.samples.size()) +
                         " of the first samples around the start pose show the board",
                     "start with the board fully in view, 0.4-0.6 m in front of the camera");
  }
  // 2. A rough hand-eye from the bootstrap samples, to plan the rest.
  HandEyeOptions rough = o.solve;
  rough.min_samples = 4;
  rough.min_rotation_deg = 5.0;
  const HandEyeResult first = solve_hand_eye(out.samples, intrinsics, rough);
  say(o, "rough hand-eye from " + std::to_string(out.samples.size()) +
             " samples: " + std::to_string(first.reprojection_px) + " px");
  // 3. Viewpoints around the board, then the final solve.
  const RobotReading now = robot.read();
  ViewpointOptions vo = o.viewpoints;
  vo.count = o.samples > out.samples.size() ? o.samples - out.samples.size() : 0;
  out.plan = plan_viewpoints(model, now.q, first.T_B_board, first.T_T_C, now.T_B_T * first.T_T_C,
                             board, intrinsics, o.cell, vo);
  for (const std::string& r : out.plan.rejections) say(o, "viewpoint candidates refused: " + r);
  for (const PlannedViewpoint& v : out.plan.viewpoints) {
    check_cancel(o);
    robot.move_to(v.q);
    out.visited.push_back(v.q);
    take("sample " + std::to_string(out.samples.size() + out.rejected.size()));
  }
  out.result = solve_hand_eye(out.samples, intrinsics, o.solve);
  return out;
}

}  // namespace drawerbench::calibration
