#include "core/planning/trial_plan.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "core/common/text.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/inverse_kinematics.hpp"
#include "core/planning/grasp.hpp"
#include "core/planning/opening_trajectory.hpp"

namespace drawerbench::planning {

namespace {

double deg(double rad) { return rad * 180.0 / M_PI; }

// The cabinet around the drawer at opening d, in the base frame.
std::vector<kinematics::ObstacleBox> cabinet_boxes(const Eigen::Isometry3d& T_B_A, double w,
                                                   double h, double d, const TrialPlanOptions& o) {
  std::vector<kinematics::ObstacleBox> boxes{carcass_box(T_B_A, w, h, o)};
  if (d > 1e-4) {
    kinematics::ObstacleBox drawer;
    drawer.name = "the opened drawer";
    drawer.pose = T_B_A * Eigen::Translation3d(-d / 2.0, 0, 0);
    drawer.size = Eigen::Vector3d(d, w, h);
    boxes.push_back(drawer);
  }
  return boxes;
}

// The cabinet around a door opened by `angle`: the carcass and the panel turned about the hinge.
std::vector<kinematics::ObstacleBox> door_boxes(const Eigen::Isometry3d& T_B_A,
                                                const DoorHinge& hinge, double w, double h,
                                                double angle, const TrialPlanOptions& o) {
  std::vector<kinematics::ObstacleBox> boxes{carcass_box(T_B_A, w, h, o)};
  if (angle > 1e-4) {
    kinematics::ObstacleBox panel;
    panel.name = "the opened door";
    panel.pose =
        door_rotation(hinge, angle) * T_B_A * Eigen::Translation3d(o.door_thickness_m / 2.0, 0, 0);
    panel.size = Eigen::Vector3d(o.door_thickness_m, w, h);
    boxes.push_back(panel);
  }
  return boxes;
}

// The grasp on the front (shared by drawers and doors): the frame at the handle (or in front of
// the front's centre), oriented as eq. 3-5, turned 90 degrees for a vertical bar, and the grasp
// TCP pose (eq. 3-13). Returns the reason when the handle is not where a handle can be.
std::string grasp_at_handle(const TrialPlanInput& in, const TrialPlanOptions& o,
                            Eigen::Isometry3d& T_A_G, geometry::T_B_T& grasp) {
  Eigen::Vector3d grasp_A(-o.handle_standoff_m, 0.0, 0.0);
  if (in.handle_C) grasp_A = in.T_C_A.inverse() * *in.handle_C;
  if (grasp_A.x() > 0.01 || grasp_A.x() < -0.12) {
    return "the handle is " + fixed(-grasp_A.x() * 1000.0, 0) +
           " mm in front of the front face; a handle stands 0-120 mm out";
  }
  if (std::abs(grasp_A.y()) > in.width_m / 2.0 + 0.02 ||
      std::abs(grasp_A.z()) > in.height_m / 2.0 + 0.02) {
    return "the handle lies outside the detected front";
  }
  T_A_G = thesis_T_A_G(0.0).isometry();
  if (o.handle == HandleOrientation::kVertical)
    T_A_G.rotate(Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitZ()));
  T_A_G.translation() = grasp_A;
  grasp =
      grasp_tcp_pose(geometry::T_B_T(in.capture_T_B_T), geometry::T_T_C(in.T_T_C),
                     geometry::T_C_A(in.T_C_A), geometry::T_A_G(T_A_G), geometry::T_T_G(in.T_T_G));
  return "";
}

void check_input(const TrialPlanInput& in, const TrialPlanOptions& o) {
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
}

// What drawer and door plans share: the feasibility of a sequence (pre-grasp, grasp, n_open
// opening waypoints, the closing ones, retreat) before anything moves. `state(pose)` is the
// part's state at a pose (drawer opening or door angle), `cabinet_at(state)` the cabinet's
// boxes then. Fills plan's poses (or its failure).
void check_sequence(const kinematics::RobotModel& model, const std::vector<PlannedPose>& seq,
                    std::size_t n_open, const std::function<double(const PlannedPose&)>& state,
                    const std::function<std::vector<kinematics::ObstacleBox>(double)>& cabinet_at,
                    const TrialPlanOptions& o, const kinematics::Joints& q_now,
                    const std::vector<kinematics::ObstacleBox>& handle_zone, TrialPlan& plan) {
  const auto fail = [&plan](const std::string& why, const std::string& where) {
    plan.feasible = false;
    plan.failure = why;
    plan.failed_pose = where;
  };
  kinematics::WorkcellModel full;
  full.floor_z_m = o.floor_z_m;
  full.clearance_m = o.clearance_m;
  full.tool_spheres = o.body_spheres;
  full.tool_spheres.insert(full.tool_spheres.end(), o.fingertip_spheres.begin(),
                           o.fingertip_spheres.end());
  full.arm_radius_m = 0.06;
  // The camera (the last body sphere) and its holder (the one before) against the forearm.
  for (std::size_t i = o.body_spheres.size() >= 2 ? o.body_spheres.size() - 2 : 0;
       i < o.body_spheres.size(); ++i) {
    full.self_spheres.push_back(o.body_spheres[i]);
  }
  kinematics::WorkcellModel body = full;
  body.tool_spheres = o.body_spheres;
  const auto cell_at = [&](const kinematics::WorkcellModel& base, double d, bool zone) {
    kinematics::WorkcellModel c = base;
    c.obstacles = cabinet_at(d);
    if (zone) c.obstacles.insert(c.obstacles.end(), handle_zone.begin(), handle_zone.end());
    c.obstacles.insert(c.obstacles.end(), o.extra_obstacles.begin(), o.extra_obstacles.end());
    return c;
  };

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
        // Force mode yields across the path (sideways for a drawer, radially and along the
        // hinge for a door: the TCP's x and y at the handle): the arm must still reach a pose
        // that far off, or the controller stops it where the compliant pose leaves its reach.
        const double m = std::min(o.compliance_margin_m, o.closed_compliance_margin_m +
                                                             o.compliance_margin_per_m * state(p));
        if (i + 1 < seq.size() && m > 0.0) {
          for (const Eigen::Vector3d& d : {Eigen::Vector3d(m, 0, 0), Eigen::Vector3d(-m, 0, 0),
                                           Eigen::Vector3d(0, m, 0), Eigen::Vector3d(0, -m, 0)}) {
            const Eigen::Isometry3d off = p.T_B_T * Eigen::Translation3d(d);
            if (kinematics::inverse_kinematics(model, off).empty()) {
              return stop(i,
                          "out of the robot's reach " + fixed(m * 100.0, 1) +
                              " cm across the path (force mode yields that far)",
                          p.name);
            }
          }
        }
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
                        "joint " + std::to_string(j + 1) + " would turn " + fixed(step, 2) +
                            " rad from " + seq[i - 1].name + " (a flip between waypoints)",
                        p.name);
          }
        }
        // The wrist singularity (q5 = 0 or pi) must not be crossed or approached: force mode
        // and straight moves fail there.
        if ((std::sin(q[4]) > 0) != (std::sin(prev[4]) > 0)) {
          return stop(i,
                      "the wrist would pass through its singularity (q5 from " + fixed(prev[4], 3) +
                          " to " + fixed(q[4], 3) + " rad) after " + seq[i - 1].name,
                      p.name);
        }
      }
      if (std::abs(std::sin(q[4])) < 0.1) {
        return stop(i, "too close to the wrist singularity (q5 = " + fixed(q[4], 3) + " rad)",
                    p.name);
      }
      if (std::abs(std::sin(q[2])) < 0.05) {
        return stop(i, "the arm would be stretched out (q3 = " + fixed(q[2], 3) + " rad)", p.name);
      }
      a.margin = std::min(a.margin, std::abs(std::sin(q[4])));
      p.q = q;
      // Collisions at the pose: fingertips count only away from the handle.
      const bool at_handle = p.name != "pre-grasp" && p.name != "retreat";
      const std::string why = kinematics::collision_reason(
          model, q, cell_at(at_handle ? body : full, state(p), !at_handle));
      if (!why.empty()) return stop(i, why, p.name);
      // Paths: the joint move to the pre-grasp, the approach, the waypoint segments, the retreat.
      const int samples = i == 0 ? 20 : 4;
      for (int s = 1; s < samples; ++s) {
        kinematics::Joints mid{};
        for (std::size_t j = 0; j < 6; ++j) mid[j] = prev[j] + (q[j] - prev[j]) * s / samples;
        const double d =
            i == 0 ? 0.0 : state(seq[i - 1]) + (state(p) - state(seq[i - 1])) * s / samples;
        const std::string w =
            kinematics::collision_reason(model, mid, cell_at(i == 0 ? full : body, d, i == 0));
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
  const std::vector<PlannedPose>& done = best->seq;
  plan.pregrasp = done[0];
  plan.grasp = done[1];
  plan.opening.assign(done.begin() + 2, done.begin() + 2 + static_cast<std::ptrdiff_t>(n_open));
  plan.closing.assign(done.begin() + 2 + static_cast<std::ptrdiff_t>(n_open), done.end() - 1);
  plan.retreat = done.back();
  plan.feasible = true;
}

}  // namespace

// The carcass behind the front plane, as far as the model tells (base frame).
kinematics::ObstacleBox carcass_box(const Eigen::Isometry3d& T_B_A, double w, double h,
                                    const TrialPlanOptions& o) {
  kinematics::ObstacleBox carcass;
  carcass.name = "the cabinet";
  carcass.pose = T_B_A * Eigen::Translation3d(o.carcass_depth_m / 2.0, 0, 0);
  carcass.size =
      Eigen::Vector3d(o.carcass_depth_m, w + 2 * o.carcass_margin_m, h + 2 * o.carcass_margin_m);
  return carcass;
}

// The zone in front of the carcass beside the front (other fronts' handles), as four slabs
// around the front's outline, base frame. Checked on the way to the pre-grasp and at the
// pre-grasp and retreat poses: at the handle the gripper's body may lean over a neighbour's edge
// farther out than its handles stand.
std::vector<kinematics::ObstacleBox> handle_zone(const Eigen::Isometry3d& T_B_A, double w, double h,
                                                 const TrialPlanOptions& o) {
  std::vector<kinematics::ObstacleBox> boxes;
  if (o.handle_zone_m <= 0.0 || o.carcass_margin_m <= 0.0) return boxes;
  const double t = o.handle_zone_m, m = o.carcass_margin_m;
  const auto slab = [&](double y, double z, double sy, double sz) {
    kinematics::ObstacleBox b;
    b.name = "the cabinet's face beside the front (other handles)";
    b.pose = T_B_A * Eigen::Translation3d(-t / 2.0, y, z);
    b.size = Eigen::Vector3d(t, sy, sz);
    boxes.push_back(b);
  };
  slab(0.0, h / 2.0 + m / 2.0, w + 2.0 * m, m);   // above
  slab(0.0, -h / 2.0 - m / 2.0, w + 2.0 * m, m);  // below
  slab(w / 2.0 + m / 2.0, 0.0, m, h);             // one side
  slab(-w / 2.0 - m / 2.0, 0.0, m, h);            // the other
  return boxes;
}

std::vector<std::pair<Eigen::Vector3d, double>> thesis_body_spheres(
    const Eigen::Isometry3d& T_T_C) {
  // The bracket that holds the camera off the flange: between the flange's axis and the
  // camera, at the camera's height (checked against the forearm like the camera).
  Eigen::Vector3d holder = T_T_C.translation();
  holder.head<2>() *= 0.6;
  return {{Eigen::Vector3d(0, 0, 0.03), 0.06},
          {Eigen::Vector3d(0, 0, 0.11), 0.065},
          {Eigen::Vector3d(0, 0, 0.19), 0.055},
          {holder, 0.03},
          {T_T_C.translation(), 0.045}};
}

std::vector<std::pair<Eigen::Vector3d, double>> thesis_fingertip_spheres() {
  return {{Eigen::Vector3d(0, 0, 0.25), 0.035}};
}

TrialPlan plan_trial(const kinematics::RobotModel& model, const TrialPlanInput& in,
                     const TrialPlanOptions& o, const kinematics::Joints& q_now) {
  check_input(in, o);
  TrialPlan plan;
  const auto fail = [&plan](const std::string& why, const std::string& where) {
    plan.feasible = false;
    plan.failure = why;
    plan.failed_pose = where;
    return plan;
  };
  plan.T_B_A = in.capture_T_B_T * in.T_T_C * in.T_C_A;
  Eigen::Isometry3d T_A_G = Eigen::Isometry3d::Identity();
  geometry::T_B_T grasp;
  if (const std::string why = grasp_at_handle(in, o, T_A_G, grasp); !why.empty())
    return fail(why, "grasp");
  plan.T_A_G = T_A_G;
  const geometry::T_T_G tg(in.T_T_G);
  // The approach axis: z_G (= x_A, into the cabinet).
  const Eigen::Vector3d approach = (plan.T_B_A * T_A_G).linear().col(2);
  const auto backed_off = [&](double m) {
    Eigen::Isometry3d T = grasp.isometry();
    T.translation() -= approach * m;
    return T;
  };
  plan.opening_m = o.opening_m ? *o.opening_m : in.largest_opening_seen_m - o.opening_margin_m;
  if (!(plan.opening_m >= o.min_opening_m)) {
    return fail("the opening length " + fixed(plan.opening_m, 3) + " m is below " +
                    fixed(o.min_opening_m, 3) + " m (the demonstration opened the drawer by " +
                    fixed(in.largest_opening_seen_m, 3) +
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

  plan.checks = {
      "inverse kinematics on one branch for every pose (no flips, away from singularities)",
      "joint limits",
      "tool and arm against the cabinet at each pose's opening",
      "floor and extra obstacles",
      "camera holder against the forearm",
      "joint path to the pre-grasp and the straight approach"};
  check_sequence(
      model, seq, opening.size(), [](const PlannedPose& p) { return p.opening_m; },
      [&](double d) { return cabinet_boxes(plan.T_B_A, in.width_m, in.height_m, d, o); }, o, q_now,
      handle_zone(plan.T_B_A, in.width_m, in.height_m, o), plan);
  return plan;
}

Eigen::Isometry3d door_rotation(const DoorHinge& hinge, double angle_rad) {
  return Eigen::Translation3d(hinge.point_B) * Eigen::AngleAxisd(angle_rad, hinge.axis_B) *
         Eigen::Translation3d(-hinge.point_B);
}

Eigen::Isometry3d door_task_frame(const DoorHinge& hinge, double angle_rad) {
  return door_rotation(hinge, angle_rad) * hinge.T_B_D0;
}

double door_angle_from_tcp(const DoorHinge& hinge, const Eigen::Isometry3d& grasp_T_B_T,
                           const Eigen::Isometry3d& T_B_T) {
  const Eigen::AngleAxisd turn(T_B_T.linear() * grasp_T_B_T.linear().transpose());
  return turn.angle() * turn.axis().dot(hinge.axis_B);
}

TrialPlan plan_door_trial(const kinematics::RobotModel& model, const TrialPlanInput& in,
                          const TrialPlanOptions& o, const kinematics::Joints& q_now) {
  check_input(in, o);
  if (!in.hinge_point_C || !in.hinge_axis_C || !in.hinge_point_C->allFinite() ||
      !in.hinge_axis_C->allFinite() || in.hinge_axis_C->norm() < 1e-9) {
    throw std::invalid_argument("plan_door_trial: a door needs a finite hinge point and axis");
  }
  if (!(o.door_step_rad > 0.005 && o.door_step_rad <= 0.35)) {
    throw std::invalid_argument("plan_door_trial: door step must be in (0.005, 0.35] rad");
  }
  TrialPlan plan;
  const auto fail = [&plan](const std::string& why, const std::string& where) {
    plan.feasible = false;
    plan.failure = why;
    plan.failed_pose = where;
    return plan;
  };
  const Eigen::Isometry3d T_B_C = in.capture_T_B_T * in.T_T_C;
  plan.T_B_A = T_B_C * in.T_C_A;
  Eigen::Isometry3d T_A_G = Eigen::Isometry3d::Identity();
  geometry::T_B_T grasp;
  if (const std::string why = grasp_at_handle(in, o, T_A_G, grasp); !why.empty())
    return fail(why, "grasp");
  plan.T_A_G = T_A_G;
  const Eigen::Isometry3d T_B_G = plan.T_B_A * T_A_G;
  const Eigen::Vector3d approach = T_B_G.linear().col(2);
  const auto backed_off = [&](double m) {
    Eigen::Isometry3d T = grasp.isometry();
    T.translation() -= approach * m;
    return T;
  };

  // The hinge: in the front's plane, the axis signed so that a positive turn swings the grasp
  // point out of the cabinet (towards -x_A).
  DoorHinge hinge;
  hinge.point_B = T_B_C * *in.hinge_point_C;
  Eigen::Vector3d u = (T_B_C.linear() * *in.hinge_axis_C).normalized();
  const Eigen::Vector3d x_A = plan.T_B_A.linear().col(0);
  if (std::abs(u.dot(x_A)) > std::sin(15.0 * M_PI / 180.0)) {
    return fail("the detected hinge axis is " +
                    fixed(deg(std::asin(std::min(1.0, std::abs(u.dot(x_A))))), 0) +
                    " degrees out of the door's plane (at most 15)",
                "hinge");
  }
  const Eigen::Vector3d g = T_B_G.translation();
  Eigen::Vector3d r = g - hinge.point_B;
  r -= u * u.dot(r);
  hinge.handle_radius_m = r.norm();
  if (hinge.handle_radius_m < o.min_door_radius_m) {
    return fail("the handle is " + fixed(hinge.handle_radius_m * 1000.0, 0) +
                    " mm from the hinge (at least " + fixed(o.min_door_radius_m * 1000.0, 0) +
                    " mm to turn the door by it)",
                "grasp");
  }
  if (hinge.handle_radius_m > in.width_m + 0.10) {
    return fail("the handle is " + fixed(hinge.handle_radius_m, 3) +
                    " m from the hinge, beyond the door's width of " + fixed(in.width_m, 3) + " m",
                "grasp");
  }
  if (u.cross(r).dot(x_A) > 0.0) u = -u;
  hinge.axis_B = u;
  // The task frame at the grasp point: x_D against the direction the grasp point moves when the
  // door opens (like x_A, into the cabinet), z_D along the hinge (the side closest to z_A).
  const Eigen::Vector3d z_A = plan.T_B_A.linear().col(2);
  const Eigen::Vector3d z_D = u.dot(z_A) >= 0.0 ? u : Eigen::Vector3d(-u);
  const Eigen::Vector3d x_D = -u.cross(r).normalized();
  hinge.T_B_D0.linear().col(0) = x_D;
  hinge.T_B_D0.linear().col(1) = z_D.cross(x_D);
  hinge.T_B_D0.linear().col(2) = z_D;
  hinge.T_B_D0.translation() = g;

  plan.opening_rad = o.door_opening_rad ? *o.door_opening_rad
                                        : std::min(o.max_door_opening_rad,
                                                   in.largest_angle_seen_rad - o.door_margin_rad);
  if (!(plan.opening_rad >= o.min_door_opening_rad)) {
    return fail("the opening angle " + fixed(deg(plan.opening_rad), 1) + " degrees is below " +
                    fixed(deg(o.min_door_opening_rad), 1) +
                    " degrees (the demonstration opened the door by " +
                    fixed(deg(in.largest_angle_seen_rad), 1) +
                    " degrees; give the angle explicitly if the door opens further)",
                "opening");
  }
  if (plan.opening_rad > M_PI / 2.0 + 1e-9) {
    return fail("the opening angle " + fixed(deg(plan.opening_rad), 1) +
                    " degrees is beyond 90 degrees (the grasp would have to turn past the "
                    "hinge's side)",
                "opening");
  }
  plan.door = hinge;
  // The sequence for an opening angle, checked: the grasp pose turned about the hinge line in
  // equal steps, with the door's angle (and the grasp point's arc length) at each pose.
  const auto attempt = [&](double opening_rad) {
    TrialPlan p = plan;
    const auto n =
        static_cast<std::size_t>(std::max(1.0, std::ceil(opening_rad / o.door_step_rad - 1e-9)));
    p.opening_rad = opening_rad;
    p.step_rad = opening_rad / static_cast<double>(n);
    p.opening_m = opening_rad * hinge.handle_radius_m;
    p.step_m = p.step_rad * hinge.handle_radius_m;
    const auto at = [&](const std::string& name, double angle) {
      PlannedPose pose{
          name, door_rotation(hinge, angle) * grasp.isometry(), {}, angle * hinge.handle_radius_m};
      pose.angle_rad = angle;
      return pose;
    };
    std::vector<PlannedPose> seq;
    seq.push_back({"pre-grasp", backed_off(o.pregrasp_backoff_m), {}, 0.0});
    seq.push_back({"grasp", grasp.isometry(), {}, 0.0});
    for (std::size_t k = 1; k <= n; ++k)
      seq.push_back(at("open " + std::to_string(k), p.step_rad * static_cast<double>(k)));
    for (std::size_t k = 1; k < n; ++k)
      seq.push_back(at("close " + std::to_string(k), p.step_rad * static_cast<double>(n - k)));
    seq.push_back({"close " + std::to_string(n), grasp.isometry(), {}, 0.0});
    seq.push_back({"retreat", backed_off(o.retreat_m), {}, 0.0});
    p.checks = {
        "inverse kinematics on one branch for every pose (no flips, away from singularities)",
        "joint limits",
        "tool and arm against the cabinet and the door panel at each pose's angle",
        "floor and extra obstacles",
        "camera holder against the forearm",
        "joint path to the pre-grasp, the straight approach and every arc segment"};
    TrialPlanOptions od = o;  // a door's arc yields more than a drawer's rails
    od.compliance_margin_m = o.door_compliance_margin_m;
    od.compliance_margin_per_m = o.door_compliance_margin_per_rad;  // the state is the angle
    check_sequence(
        model, seq, n, [](const PlannedPose& pose) { return pose.angle_rad; },
        [&](double angle) {
          return door_boxes(plan.T_B_A, hinge, in.width_m, in.height_m, angle, o);
        },
        od, q_now, handle_zone(plan.T_B_A, in.width_m, in.height_m, o), p);
    return p;
  };
  TrialPlan result = attempt(plan.opening_rad);
  // With the default angle, a door the robot cannot follow all the way is opened as far as it
  // can (down to the minimum): the angle of the last opening waypoint before the failing one.
  const double wanted = plan.opening_rad;
  while (!result.feasible && !o.door_opening_rad && o.door_open_as_far_as_feasible) {
    const std::string& where = result.failed_pose;
    const std::string tag = where.rfind("path to ", 0) == 0 ? where.substr(8) : where;
    if (tag.rfind("open ", 0) != 0) break;
    const int k = std::stoi(tag.substr(5));
    const double shorter = result.step_rad * (k - 1);
    if (k < 2 || shorter < o.min_door_opening_rad - 1e-9) break;
    const std::string why = result.failure + " at " + where;
    result = attempt(shorter);
    if (result.feasible) {
      result.checks.push_back("opening limited to " + fixed(deg(shorter), 1) + " of " +
                              fixed(deg(wanted), 1) + " degrees: further, " + why);
    }
  }
  return result;
}

}  // namespace drawerbench::planning
