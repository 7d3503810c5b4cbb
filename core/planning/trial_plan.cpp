#include "core/planning/trial_plan.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/inverse_kinematics.hpp"
#include "core/planning/grasp.hpp"
#include "core/planning/opening_trajectory.hpp"

namespace drawerbench::planning {

namespace {

std::string fmt(double v, int p = 3) {
  std::ostringstream s;
  s.precision(p);
  s << std::fixed << v;
  return s.str();
}

// The cabinet around the drawer at opening d, in the base frame.
std::vector<kinematics::ObstacleBox> cabinet_boxes(const Eigen::Isometry3d& T_B_A, double w,
                                                   double h, double d, const TrialPlanOptions& o) {
  std::vector<kinematics::ObstacleBox> boxes;
  kinematics::ObstacleBox carcass;
  carcass.name = "the cabinet";
  carcass.pose = T_B_A * Eigen::Translation3d(o.carcass_depth_m / 2.0, 0, 0);
  carcass.size =
      Eigen::Vector3d(o.carcass_depth_m, w + 2 * o.carcass_margin_m, h + 2 * o.carcass_margin_m);
  boxes.push_back(carcass);
  if (d > 1e-4) {
    kinematics::ObstacleBox drawer;
    drawer.name = "the opened drawer";
    drawer.pose = T_B_A * Eigen::Translation3d(-d / 2.0, 0, 0);
    drawer.size = Eigen::Vector3d(d, w, h);
    boxes.push_back(drawer);
  }
  return boxes;
}

}  // namespace

std::vector<std::pair<Eigen::Vector3d, double>> thesis_body_spheres(
    const Eigen::Isometry3d& T_T_C) {
  return {{Eigen::Vector3d(0, 0, 0.03), 0.06},
          {Eigen::Vector3d(0, 0, 0.11), 0.065},
          {Eigen::Vector3d(0, 0, 0.19), 0.055},
          {T_T_C.translation(), 0.045}};
}

std::vector<std::pair<Eigen::Vector3d, double>> thesis_fingertip_spheres() {
  return {{Eigen::Vector3d(0, 0, 0.25), 0.035}};
}

TrialPlan plan_trial(const kinematics::RobotModel& model, const TrialPlanInput& in,
                     const TrialPlanOptions& o, const kinematics::Joints& q_now) {
  for (const Eigen::Matrix4d& m :
       {in.T_C_A.matrix(), in.T_T_C.matrix(), in.T_T_G.matrix(), in.capture_T_B_T.matrix()}) {
    if (!m.allFinite()) throw std::invalid_argument("plan_trial: non-finite transform");
  }
  if (!(in.width_m > 0.0 && in.height_m > 0.0) || !std::isfinite(in.width_m + in.height_m)) {
    throw std::invalid_argument("plan_trial: the front's width and height must be > 0");
  }
  if (!(o.step_m > 0.005 && o.step_m <= 0.2)) {
    throw std::invalid_argument("plan_trial: step must be in (0.005, 0.2] m");
  }
  TrialPlan plan;
  const auto fail = [&plan](const std::string& why, const std::string& where) {
    plan.feasible = false;
    plan.failure = why;
    plan.failed_pose = where;
    return plan;
  };
  plan.T_B_A = in.capture_T_B_T * in.T_T_C * in.T_C_A;
  // The grasp frame at the handle (or in front of the front's centre), oriented as eq. 3-5.
  Eigen::Vector3d grasp_A(-o.handle_standoff_m, 0.0, 0.0);
  if (in.handle_C) grasp_A = in.T_C_A.inverse() * *in.handle_C;
  if (grasp_A.x() > 0.01 || grasp_A.x() < -0.12) {
    return fail("the handle is " + fmt(-grasp_A.x() * 1000.0, 0) +
                    " mm in front of the front face; a handle stands 0-120 mm out",
                "grasp");
  }
  if (std::abs(grasp_A.y()) > in.width_m / 2.0 + 0.02 ||
      std::abs(grasp_A.z()) > in.height_m / 2.0 + 0.02) {
    return fail("the handle lies outside the detected front", "grasp");
  }
  Eigen::Isometry3d T_A_G = thesis_T_A_G(0.0).isometry();
  if (o.handle == HandleOrientation::kVertical)
    T_A_G.rotate(Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitZ()));
  T_A_G.translation() = grasp_A;
  plan.T_A_G = T_A_G;
  const geometry::T_T_G tg(in.T_T_G);
  const geometry::T_B_T grasp =
      grasp_tcp_pose(geometry::T_B_T(in.capture_T_B_T), geometry::T_T_C(in.T_T_C),
                     geometry::T_C_A(in.T_C_A), geometry::T_A_G(T_A_G), tg);
  // The approach axis: z_G (= x_A, into the cabinet).
  const Eigen::Vector3d approach = (plan.T_B_A * T_A_G).linear().col(2);
  const auto backed_off = [&](double m) {
    Eigen::Isometry3d T = grasp.isometry();
    T.translation() -= approach * m;
    return T;
  };
  plan.opening_m = o.opening_m ? *o.opening_m : in.largest_opening_seen_m - o.opening_margin_m;
  if (!(plan.opening_m >= o.min_opening_m)) {
    return fail("the opening length " + fmt(plan.opening_m) + " m is below " +
                    fmt(o.min_opening_m) + " m (the demonstration opened the drawer by " +
                    fmt(in.largest_opening_seen_m) +
                    " m; give the length explicitly if the drawer opens further)",
                "opening");
  }
  const auto opening =
      opening_waypoints_for_length(grasp, tg, geometry::T_A_G(T_A_G), plan.opening_m, o.step_m);
  plan.step_m = plan.opening_m / static_cast<double>(opening.size());

  // The sequence to check, with the drawer's opening at each pose.
  std::vector<PlannedPose> seq;
  seq.push_back({"pre-grasp", backed_off(o.pregrasp_backoff_m), {}, 0.0});
  seq.push_back({"grasp", grasp.isometry(), {}, 0.0});
  for (std::size_t k = 0; k < opening.size(); ++k) {
    seq.push_back(
        {"open " + std::to_string(k + 1), opening[k].isometry(), {}, plan.step_m * (k + 1.0)});
  }
  for (std::size_t k = 0; k + 1 < opening.size(); ++k) {
    const std::size_t j = opening.size() - 2 - k;
    seq.push_back(
        {"close " + std::to_string(k + 1), opening[j].isometry(), {}, plan.step_m * (j + 1.0)});
  }
  seq.push_back({"close " + std::to_string(opening.size()), grasp.isometry(), {}, 0.0});
  seq.push_back({"retreat", backed_off(o.retreat_m), {}, 0.0});

  kinematics::WorkcellModel full;
  full.floor_z_m = o.floor_z_m;
  full.clearance_m = o.clearance_m;
  full.tool_spheres = o.body_spheres;
  full.tool_spheres.insert(full.tool_spheres.end(), o.fingertip_spheres.begin(),
                           o.fingertip_spheres.end());
  full.arm_radius_m = 0.06;
  if (!o.body_spheres.empty()) full.self_spheres = {o.body_spheres.back()};
  kinematics::WorkcellModel body = full;
  body.tool_spheres = o.body_spheres;
  const auto cell_at = [&](const kinematics::WorkcellModel& base, double d) {
    kinematics::WorkcellModel c = base;
    c.obstacles = cabinet_boxes(plan.T_B_A, in.width_m, in.height_m, d, o);
    c.obstacles.insert(c.obstacles.end(), o.extra_obstacles.begin(), o.extra_obstacles.end());
    return c;
  };
  plan.checks = {
      "inverse kinematics on one branch for every pose (no flips, away from singularities)",
      "joint limits",
      "tool and arm against the cabinet at each pose's opening",
      "floor and extra obstacles",
      "camera holder against the forearm",
      "joint path to the pre-grasp and the straight approach"};

  // Every IK branch of the grasp pose is tried; the others are chained nearest-neighbour from it
  // (the pre-grasp backwards, the waypoints forwards). The feasible branch furthest from the
  // wrist singularity wins; if none is feasible, the failure of the branch that got furthest.
  struct Attempt {
    std::vector<PlannedPose> seq;
    std::size_t reached = 0;
    std::string failure, where;
    double margin = 0.0;  // smallest |sin q5| along the plan
  };
  const auto check_branch = [&](const kinematics::Joints& grasp_q) {
    Attempt a;
    a.seq = seq;
    a.margin = 1.0;
    const auto stop = [&a](std::size_t i, const std::string& why, const std::string& where) {
      a.reached = i;
      a.failure = why;
      a.where = where;
      return a;
    };
    std::vector<kinematics::Joints> qs(seq.size());
    const auto pre = kinematics::inverse_kinematics(model, seq[0].T_B_T);
    if (pre.empty()) {
      return stop(0,
                  kinematics::is_reachable(model, seq[0].T_B_T)
                      ? "no inverse kinematics solution within the joint limits"
                      : "out of the robot's reach",
                  seq[0].name);
    }
    qs[0] = *kinematics::nearest_solution(model, pre, grasp_q);
    qs[1] = grasp_q;
    for (std::size_t i = 0; i < seq.size(); ++i) {
      PlannedPose& p = a.seq[i];
      if (i >= 2) {
        const auto solutions = kinematics::inverse_kinematics(model, p.T_B_T);
        if (solutions.empty()) {
          return stop(i,
                      kinematics::is_reachable(model, p.T_B_T)
                          ? "no inverse kinematics solution within the joint limits"
                          : "out of the robot's reach",
                      p.name);
        }
        const auto q = kinematics::nearest_solution(model, solutions, qs[i - 1]);
        if (!q)
          return stop(i, "no solution within the joint limits near the previous pose", p.name);
        qs[i] = *q;
      }
      const kinematics::Joints& q = qs[i];
      const kinematics::Joints& prev = i == 0 ? q_now : qs[i - 1];
      if (i > 0) {
        // One branch: no joint turning far between neighbouring poses (an elbow or wrist flip).
        for (std::size_t j = 0; j < 6; ++j) {
          const double step = std::abs(q[j] - prev[j]);
          // The approach and the retreat are longer moves than a waypoint step.
          const bool long_move = i == 1 || i + 1 == seq.size();
          const double limit = long_move ? 2.0 * o.max_joint_step_rad : o.max_joint_step_rad;
          if (step > limit) {
            return stop(i,
                        "joint " + std::to_string(j + 1) + " would turn " + fmt(step, 2) +
                            " rad from " + seq[i - 1].name + " (a flip between waypoints)",
                        p.name);
          }
        }
        // The wrist singularity (q5 = 0 or pi) must not be crossed or approached: force mode
        // and straight moves fail there.
        if ((std::sin(q[4]) > 0) != (std::sin(prev[4]) > 0)) {
          return stop(i,
                      "the wrist would pass through its singularity (q5 from " + fmt(prev[4], 3) +
                          " to " + fmt(q[4], 3) + " rad) after " + seq[i - 1].name,
                      p.name);
        }
      }
      if (std::abs(std::sin(q[4])) < 0.1) {
        return stop(i, "too close to the wrist singularity (q5 = " + fmt(q[4], 3) + " rad)",
                    p.name);
      }
      if (std::abs(std::sin(q[2])) < 0.05) {
        return stop(i, "the arm would be stretched out (q3 = " + fmt(q[2], 3) + " rad)", p.name);
      }
      a.margin = std::min(a.margin, std::abs(std::sin(q[4])));
      p.q = q;
      // Collisions at the pose: fingertips count only away from the handle.
      const bool at_handle = p.name != "pre-grasp" && p.name != "retreat";
      const std::string why =
          kinematics::collision_reason(model, q, cell_at(at_handle ? body : full, p.opening_m));
      if (!why.empty()) return stop(i, why, p.name);
      // Paths: the joint move to the pre-grasp, the approach, the waypoint segments, the retreat.
      const int samples = i == 0 ? 20 : 4;
      for (int s = 1; s < samples; ++s) {
        kinematics::Joints mid{};
        for (std::size_t j = 0; j < 6; ++j) mid[j] = prev[j] + (q[j] - prev[j]) * s / samples;
        const double d =
            i == 0 ? 0.0
                   : seq[i - 1].opening_m + (p.opening_m - seq[i - 1].opening_m) * s / samples;
        const std::string w =
            kinematics::collision_reason(model, mid, cell_at(i == 0 ? full : body, d));
        if (!w.empty()) return stop(i, "on the way: " + w, "path to " + p.name);
      }
    }
    a.reached = seq.size();
    return a;
  };
  const auto grasp_solutions = kinematics::inverse_kinematics(model, seq[1].T_B_T);
  if (grasp_solutions.empty()) {
    return fail(kinematics::is_reachable(model, seq[1].T_B_T)
                    ? "no inverse kinematics solution within the joint limits"
                    : "out of the robot's reach",
                "grasp");
  }
  std::optional<Attempt> best;
  std::vector<Attempt> failed;
  for (const auto& g0 : grasp_solutions) {
    const auto g = kinematics::wrap_near(model, g0, q_now);
    Attempt a = check_branch(g ? *g : g0);
    if (a.reached == seq.size()) {
      if (!best || a.margin > best->margin) best = a;
    } else {
      failed.push_back(a);
    }
  }
  if (!best) {
    // The arm configuration that got furthest first, then what stopped the others.
    std::stable_sort(failed.begin(), failed.end(),
                     [](const Attempt& a, const Attempt& b) { return a.reached > b.reached; });
    std::string others;
    for (std::size_t i = 1; i < failed.size(); ++i) {
      const std::string item = failed[i].failure + " at " + failed[i].where;
      if (others.find(item) == std::string::npos &&
          failed[0].failure + " at " + failed[0].where != item) {
        others += (others.empty() ? "" : "; ") + item;
      }
    }
    return fail(
        failed[0].failure + (others.empty() ? "" : " (other arm configurations: " + others + ")"),
        failed[0].where);
  }
  seq = best->seq;
  plan.pregrasp = seq[0];
  plan.grasp = seq[1];
  plan.opening.assign(seq.begin() + 2,
                      seq.begin() + 2 + static_cast<std::ptrdiff_t>(opening.size()));
  plan.closing.assign(seq.begin() + 2 + static_cast<std::ptrdiff_t>(opening.size()), seq.end() - 1);
  plan.retreat = seq.back();
  plan.feasible = true;
  return plan;
}

}  // namespace drawerbench::planning
