// drawerctl plan --model M --calibration C: grasp, opening path and feasibility from a detected
// model (issue 9, planning).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/drawerctl/cli_args.hpp"
#include "app/drawerctl/commands.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/common/input_error.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/recording/demonstration.hpp"
#include "core/vision/model_json.hpp"
#include "core/workflow/trial_setup.hpp"

namespace drawerbench::cli {

namespace {

struct TrialPlanCliOptions {
  std::string model, calibration, demo, capture_pose, q_now;
  std::string robot = "ur5", robot_file;
  double opening_m = 0.0;  // 0: from the demonstration
  double step_m = 0.05;
  double opening_deg = 0.0;  // doors; 0: from the demonstration
  double step_deg = 5.0;
  std::string handle = "horizontal";
  bool json = false;
};

nlohmann::json pose_json(const planning::PlannedPose& p) {
  return {{"name", p.name},
          {"tcp_pose", geometry::to_ur_pose(p.T_B_T).to_array()},
          {"q", p.q},
          {"opening_m", p.opening_m},
          {"angle_rad", p.angle_rad}};
}

int run_trial_plan(const TrialPlanCliOptions& o) {
  const vision::DetectionResult model = vision::read_model(o.model);
  const calibration::CalibrationFile cal = calibration::read_calibration(o.calibration);
  Eigen::Isometry3d capture = Eigen::Isometry3d::Identity();
  std::optional<kinematics::Joints> q_now;
  if (!o.demo.empty()) {
    const auto meta = recording::read_demonstration_meta(o.demo);
    capture = geometry::to_isometry(geometry::UrPose::from_array(meta.frames.front().tcp_pose));
    q_now = meta.frames.front().joints;
  } else if (!o.capture_pose.empty()) {
    capture = geometry::to_isometry(geometry::UrPose::from_array(
        parse_array<6>(o.capture_pose, "--capture-pose", "0.1,-0.4,0.5,2.2,-2.2,0")));
  } else {
    throw InputError("--demo/--capture-pose", "", "the capture pose is missing",
                     "give the demonstration folder (--demo DIR) or the TCP pose it was recorded "
                     "from (--capture-pose x,y,z,rx,ry,rz)");
  }
  if (!o.q_now.empty()) q_now = parse_array<6>(o.q_now, "--q", "0,-1.57,1.57,-1.57,-1.57,0");
  const kinematics::RobotModel robot = select_robot(o.robot, o.robot_file);
  workflow::TrialPlanRequest req;
  req.model = &model;
  req.calibration = &cal;
  req.capture_T_B_T = capture;
  req.q_now = q_now;
  req.options.step_m = o.step_m;
  if (o.opening_m > 0.0) req.options.opening_m = o.opening_m;
  if (o.opening_deg > 0.0) req.options.door_opening_rad = o.opening_deg * M_PI / 180.0;
  if (!(o.step_deg > 0.5 && o.step_deg <= 20.0)) {
    throw InputError("--step-deg", "", "value " + std::to_string(o.step_deg),
                     "use 0.5..20 degrees");
  }
  req.options.door_step_rad = o.step_deg * M_PI / 180.0;
  if (o.handle == "vertical") {
    req.options.handle = planning::HandleOrientation::kVertical;
  } else if (o.handle != "horizontal") {
    throw InputError("--handle", "", "\"" + o.handle + "\"", "use horizontal or vertical");
  }
  const planning::TrialPlan plan = workflow::plan_from_model(robot, req, o.model, o.calibration);
  if (o.json) {
    nlohmann::json poses = nlohmann::json::array();
    if (plan.feasible) {
      poses.push_back(pose_json(plan.pregrasp));
      poses.push_back(pose_json(plan.grasp));
      for (const auto& p : plan.opening) poses.push_back(pose_json(p));
      for (const auto& p : plan.closing) poses.push_back(pose_json(p));
      poses.push_back(pose_json(plan.retreat));
    }
    print_json({{"feasible", plan.feasible},
                {"failure", plan.failure},
                {"failed_pose", plan.failed_pose},
                {"opening_m", plan.opening_m},
                {"step_m", plan.step_m},
                {"door", plan.door.has_value()},
                {"opening_rad", plan.opening_rad},
                {"step_rad", plan.step_rad},
                {"T_B_A", geometry::to_ur_pose(plan.T_B_A).to_array()},
                {"checks", plan.checks},
                {"poses", poses}});
  } else if (plan.feasible) {
    if (plan.door) {
      std::cout << "plan: open the door by " << std::fixed << std::setprecision(1)
                << plan.opening_rad * 180.0 / M_PI << " deg in steps of "
                << plan.step_rad * 180.0 / M_PI << " deg (the handle " << std::setprecision(3)
                << plan.door->handle_radius_m << " m from the hinge); every pose passed:";
    } else {
      std::cout << "plan: open by " << std::fixed << std::setprecision(3) << plan.opening_m
                << " m in steps of " << plan.step_m << " m; every pose passed:";
    }
    for (const auto& c : plan.checks) std::cout << "\n  - " << c;
    std::cout << "\n";
    const auto line = [](const planning::PlannedPose& p) {
      std::cout << "  " << std::setw(10) << std::left << p.name << std::right << " "
                << human_pose(geometry::to_ur_pose(p.T_B_T)) << "  q "
                << human_list({p.q.begin(), p.q.end()}) << "\n";
    };
    line(plan.pregrasp);
    line(plan.grasp);
    for (const auto& p : plan.opening) line(p);
    for (const auto& p : plan.closing) line(p);
    line(plan.retreat);
  } else {
    std::cout << "plan refused at " << plan.failed_pose << ": " << plan.failure << "\n";
  }
  return plan.feasible ? 0 : 3;
}

}  // namespace

void add_trial_plan_commands(CLI::App& app, int& exit_code) {
  CLI::App* plan = app.get_subcommand("plan");
  plan->require_subcommand(0, 1);
  auto o = std::make_shared<TrialPlanCliOptions>();
  plan->add_option("--model", o->model, "detected model (drawerctl detect --out)");
  plan->add_option("--calibration", o->calibration, "calibration file (drawerctl calibrate)");
  plan->add_option("--demo", o->demo, "the demonstration (capture pose and joints)");
  plan->add_option("--capture-pose", o->capture_pose, "TCP pose at the capture, x,y,z,rx,ry,rz");
  plan->add_option("--q", o->q_now, "the robot's joints now (default: the capture's)");
  plan->add_option("--robot", o->robot, "robot model")->capture_default_str();
  plan->add_option("--robot-file", o->robot_file, "robot model file");
  plan->add_option("--opening", o->opening_m,
                   "drawers: opening length, m (default: demonstrated - 3 cm)");
  plan->add_option("--step", o->step_m, "waypoint spacing, m")->capture_default_str();
  plan->add_option("--opening-deg", o->opening_deg,
                   "doors: opening angle, degrees (default: demonstrated - 5, at most 60)");
  plan->add_option("--step-deg", o->step_deg, "doors: waypoint spacing along the arc, degrees")
      ->capture_default_str();
  plan->add_option("--handle", o->handle, "horizontal or vertical bar")->capture_default_str();
  plan->add_flag("--json", o->json, "print JSON");
  plan->callback([plan, o, &exit_code] {
    if (!plan->get_subcommands().empty()) return;
    if (o->model.empty() || o->calibration.empty()) {
      throw InputError(
          "plan", "", "--model and --calibration are required",
          "drawerctl plan --model model.json --calibration calibration.json --demo DIR "
          "(or one of the subcommands: tcp-to-gripper, waypoints)");
    }
    exit_code = run_trial_plan(*o);
  });
}

}  // namespace drawerbench::cli
