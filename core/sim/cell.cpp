#include "core/sim/cell.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/kinematics/forward_kinematics.hpp"

namespace drawerbench::sim {

namespace {

constexpr double kGravity = 9.81;
// Extra friction from the load on the rails (binding of a misaligned pull).
constexpr double kRailFrictionCoefficient = 0.1;
constexpr double kStickSpeed = 1e-4;
// Length of the fingertip pad along z_G that can hold a handle.
constexpr double kPadLength = 0.035;
// Forearm capsule radius (UR5: about 75 mm tube).
constexpr double kForearmRadius = 0.045;

enum Part { kFingerA = 0, kFingerB, kFingerC, kBody, kCamera, kHolder, kPartCount };
const char* const kPartNames[kPartCount] = {"gripper finger A", "gripper finger B",
                                            "gripper finger C", "gripper body",
                                            "camera",           "camera holder"};

struct Sphere {
  Eigen::Vector3d local;  // in the part's frame (G for gripper parts, C camera, F holder)
  double r;
  int part;
};

struct Box {
  std::string name;
  CellBox::Kind kind = CellBox::Kind::kObstacle;
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();  // in its articulation's A (or B)
  Eigen::Vector3d half;
  int art = -1;  // articulation index, -1 static
  bool handle = false;
  Appearance appearance;
};

struct Articulation {
  std::string name;
  bool door = false;
  Eigen::Isometry3d closed = Eigen::Isometry3d::Identity();          // T_B_A at position 0 (drawer)
  Eigen::Isometry3d hinge = Eigen::Isometry3d::Identity();           // T_B_H (door)
  Eigen::Isometry3d hinge_to_front = Eigen::Isometry3d::Identity();  // T_H_A (door)
  double sign = 1.0;
  double q = 0.0, qd = 0.0, lo = 0.0, hi = 0.0;
  double inertia = 1.0, coulomb = 0.0, viscous = 0.0;
  double k_lateral = 1e5, k_rotational = 1e4;
  Eigen::Vector3d handle_center = Eigen::Vector3d::Zero();  // in A
  double handle_radius = 0.006, handle_length = 0.1;
  Eigen::Vector3d rail_force = Eigen::Vector3d::Zero();
  double generalized_force = 0.0;  // accumulated in a step

  Eigen::Isometry3d pose() const {
    if (!door) return closed * Eigen::Translation3d(-q, 0.0, 0.0);
    return hinge * Eigen::AngleAxisd(sign * q, Eigen::Vector3d::UnitZ()) * hinge_to_front;
  }
  // Velocity of a point (base frame) per unit of q, and angular velocity per unit of q.
  Eigen::Vector3d j_linear(const Eigen::Vector3d& p) const {
    if (!door) return -closed.linear().col(0);
    return angular_axis().cross(p - hinge.translation());
  }
  Eigen::Vector3d angular_axis() const {
    return door ? Eigen::Vector3d(sign * hinge.linear().col(2)) : Eigen::Vector3d::Zero();
  }
};

// Signed distance from a point (given in the box's frame) to a box centred there (negative
// inside) and the outward normal at the closest point, in the box's frame.
double box_distance_local(const Eigen::Vector3d& half, const Eigen::Vector3d& local,
                          Eigen::Vector3d& n_local) {
  const Eigen::Vector3d q = local.cwiseAbs() - half;
  if ((q.array() > 0.0).any()) {
    const Eigen::Vector3d outside = q.cwiseMax(0.0);
    n_local = outside;
    for (int i = 0; i < 3; ++i) n_local[i] = local[i] < 0.0 ? -n_local[i] : n_local[i];
    const double d = outside.norm();
    n_local /= d;
    return d;
  }
  int axis = 0;
  q.maxCoeff(&axis);
  n_local.setZero();
  n_local[axis] = local[axis] < 0.0 ? -1.0 : 1.0;
  return q[axis];
}

double segment_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// Spheres filling a box of the given size centred at `center` (axes of the part's frame).
void add_box_spheres(std::vector<Sphere>& out, const Eigen::Vector3d& center,
                     const Eigen::Vector3d& size, int part) {
  const double r = size.minCoeff() / 2.0;
  std::array<int, 3> n{};
  for (int i = 0; i < 3; ++i) {
    n[static_cast<std::size_t>(i)] =
        std::max(1, static_cast<int>(std::ceil((size[i] - 2.0 * r) / r)) + 1);
  }
  for (int i = 0; i < n[0]; ++i) {
    for (int j = 0; j < n[1]; ++j) {
      for (int k = 0; k < n[2]; ++k) {
        Eigen::Vector3d c = center;
        const std::array<int, 3> idx{i, j, k};
        for (int a = 0; a < 3; ++a) {
          const int m = n[static_cast<std::size_t>(a)];
          const double span = size[a] - 2.0 * r;
          c[a] += m == 1 ? 0.0 : -span / 2.0 + span * idx[static_cast<std::size_t>(a)] / (m - 1);
        }
        out.push_back({c, r, part});
      }
    }
  }
}

}  // namespace

struct SimCell::Impl {
  const Scenario& scenario;
  std::vector<Articulation> arts;
  std::vector<Box> boxes;
  std::vector<Sphere> spheres;  // fixed parts (body, camera, holder)
  std::vector<Sphere> fingers;  // rebuilt from the finger positions every cycle
  Eigen::Isometry3d T_F_G, T_F_C, T_F_S;
  std::array<double, 3> finger_positions{};
  // Between fingers B and C along x_G: the scissor axis turns them towards each other in pinch
  // mode (a knob fits between A and the pair) and apart in wide mode.
  double spread_m = 0.055;

  // Grasp coupling.
  int grasped = -1;
  Eigen::Isometry3d T_A_G0 = Eigen::Isometry3d::Identity();
  bool slip_lockout = false;  // after a slip, until the fingers get a new position request
  std::uint8_t slip_request = 0;
  int candidate = -1;

  // Sensor noise state.
  std::mt19937_64 rng;
  // Unit normal deviates by Box-Muller on the engine's raw output: the same sequence with every
  // standard library (std::normal_distribution's algorithm is implementation-defined).
  double unit() {
    const double u1 = 1.0 - static_cast<double>(rng() >> 11) * 0x1.0p-53;
    const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  Vector6d noise = Vector6d::Zero();
  Vector6d drift = Vector6d::Zero();
  bool noise_started = false;

  struct World {
    Eigen::Vector3d p;
    double r;
    int part;
  };
  std::vector<World> world;  // tool spheres in the base frame (reused every step)

  // Last flange state (for finger sphere poses between cycles).
  Eigen::Isometry3d T_B_F = Eigen::Isometry3d::Identity();

  explicit Impl(const Scenario& s) : scenario(s), rng(s.seed ^ 0x5eed5eedULL) {}

  void build();
  void rebuild_fingers();
  Eigen::Isometry3d box_pose(const Box& b) const {
    return b.art < 0 ? b.local : arts[static_cast<std::size_t>(b.art)].pose() * b.local;
  }
  std::array<std::optional<double>, 3> finger_contacts(int art,
                                                       const Eigen::Isometry3d& T_B_G) const;
};

void SimCell::Impl::build() {
  const Eigen::Isometry3d T_B_W = scenario.base_pose.inverse();
  T_F_G = scenario.tool.gripper_mount;
  T_F_C = scenario.tool.camera_mount;
  T_F_S = scenario.tool.ft_sensor.mount;
  for (const auto& o : scenario.obstacles) {
    boxes.push_back({o.name, CellBox::Kind::kObstacle, T_B_W * o.pose, o.size_m / 2.0, -1, false,
                     o.appearance});
  }
  const auto add_handle = [this](const HandleSpec& h, int art, const std::string& name) {
    const Eigen::Vector3d c(-h.standoff_m, h.offset_m.x(), h.offset_m.y());
    const double r = h.diameter_m / 2.0;
    Articulation& a = arts[static_cast<std::size_t>(art)];
    a.handle_center = c;
    a.handle_radius = r;
    a.handle_length = h.length_m;
    if (h.shape == HandleSpec::Shape::kBar) {
      boxes.push_back({name + " handle", CellBox::Kind::kHandle,
                       Eigen::Isometry3d(Eigen::Translation3d(c)),
                       Eigen::Vector3d(r, h.length_m / 2.0, r), art, true, h.appearance});
      for (double side : {-1.0, 1.0}) {
        const double y = c.y() + side * std::max(0.0, h.length_m / 2.0 - 0.008);
        const double post = h.standoff_m - r;
        if (post > 1e-4) {
          boxes.push_back({name + " handle post", CellBox::Kind::kHandle,
                           Eigen::Isometry3d(Eigen::Translation3d(-post / 2.0, y, c.z())),
                           Eigen::Vector3d(post / 2.0, 0.004, 0.004), art, true, h.appearance});
        }
      }
    } else {
      a.handle_radius = h.length_m / 2.0;
      boxes.push_back({name + " knob", CellBox::Kind::kHandle,
                       Eigen::Isometry3d(Eigen::Translation3d(-h.standoff_m / 2.0, c.y(), c.z())),
                       Eigen::Vector3d(h.standoff_m / 2.0, h.length_m / 2.0, h.length_m / 2.0), art,
                       true, h.appearance});
    }
  };
  for (const auto& cab : scenario.cabinets) {
    const Eigen::Isometry3d T_B_K = T_B_W * cab.pose;
    boxes.push_back({cab.name, CellBox::Kind::kCarcass,
                     T_B_K * Eigen::Translation3d(cab.size_m.x() / 2.0, 0.0, 0.0), cab.size_m / 2.0,
                     -1, false, cab.appearance});
    for (const auto& d : cab.drawers) {
      Articulation a;
      a.name = cab.name + "/" + d.name;
      a.closed = T_B_K * Eigen::Translation3d(-d.front_thickness_m, d.center_m.x(), d.center_m.y());
      a.q = d.initial_opening_m;
      a.lo = 0.0;
      a.hi = d.travel_m;
      a.inertia = d.mass_kg;
      a.coulomb = d.coulomb_friction_n;
      a.viscous = d.viscous_friction_n_s_per_m;
      a.k_lateral = d.rail_lateral_stiffness_n_per_m;
      a.k_rotational = d.rail_rotational_stiffness_nm_per_rad;
      const int idx = static_cast<int>(arts.size());
      arts.push_back(a);
      const double t = d.front_thickness_m;
      boxes.push_back({a.name + " front", CellBox::Kind::kFront,
                       Eigen::Isometry3d(Eigen::Translation3d(t / 2.0, 0.0, 0.0)),
                       Eigen::Vector3d(t / 2.0, d.width_m / 2.0, d.height_m / 2.0), idx, false,
                       d.appearance});
      boxes.push_back({a.name + " box", CellBox::Kind::kDrawerBox,
                       Eigen::Isometry3d(Eigen::Translation3d(t + d.depth_m / 2.0, 0.0, -0.01)),
                       Eigen::Vector3d(d.depth_m / 2.0, std::max(0.01, d.width_m / 2.0 - 0.02),
                                       std::max(0.01, d.height_m / 2.0 - 0.03)),
                       idx, false, d.appearance});
      add_handle(d.handle, idx, a.name);
    }
    for (const auto& d : cab.doors) {
      Articulation a;
      a.name = cab.name + "/" + d.name;
      a.door = true;
      const double side = d.hinge == DoorSpec::Hinge::kLeft ? 1.0 : -1.0;  // +y_K is the left
      a.closed = T_B_K * Eigen::Translation3d(-d.thickness_m, d.center_m.x(), d.center_m.y());
      a.hinge = a.closed * Eigen::Translation3d(d.thickness_m, side * d.width_m / 2.0, 0.0);
      a.hinge_to_front = a.hinge.inverse() * a.closed;
      a.sign = -side;  // the free edge swings out of the cabinet (towards -x_A)
      a.q = d.initial_angle_rad;
      a.lo = d.min_angle_rad;
      a.hi = d.max_angle_rad;
      a.inertia = d.mass_kg * d.width_m * d.width_m / 3.0;
      a.coulomb = d.coulomb_friction_nm;
      a.viscous = d.viscous_friction_nm_s_per_rad;
      a.k_lateral = d.hinge_stiffness_n_per_m;
      a.k_rotational = d.hinge_rotational_stiffness_nm_per_rad;
      const int idx = static_cast<int>(arts.size());
      arts.push_back(a);
      boxes.push_back({a.name + " panel", CellBox::Kind::kPanel,
                       Eigen::Isometry3d(Eigen::Translation3d(d.thickness_m / 2.0, 0.0, 0.0)),
                       Eigen::Vector3d(d.thickness_m / 2.0, d.width_m / 2.0, d.height_m / 2.0), idx,
                       false, d.appearance});
      add_handle(d.handle, idx, a.name);
    }
  }
  // Fixed tool parts: the palm behind the fingers (G), the camera (C) and its holder (F).
  const GripperSpec& g = scenario.tool.gripper;
  const double body_z = -(g.finger_length_m + g.body_size_m.z() / 2.0) + 0.005;
  add_box_spheres(spheres, Eigen::Vector3d(0.0, 0.0, body_z), g.body_size_m, kBody);
  add_box_spheres(spheres, Eigen::Vector3d::Zero(), scenario.tool.camera_size_m, kCamera);
  Eigen::Vector3d holder_center = T_F_C.translation();
  holder_center.head<2>() *= 0.6;
  add_box_spheres(spheres, holder_center, scenario.tool.holder_size_m, kHolder);
  spread_m = scenario.tool.gripper.finger_spread_m;
  rebuild_fingers();
}

void SimCell::Impl::rebuild_fingers() {
  const GripperSpec& g = scenario.tool.gripper;
  fingers.clear();
  const double r = g.finger_radius_m;
  const double tip = 0.005;
  for (int f = 0; f < 3; ++f) {
    const double gap = g.open_gap_m * (1.0 - finger_positions[static_cast<std::size_t>(f)] / 255.0);
    // Fingers close along y_G: finger A on -y_G, B and C on +y_G, spread along x_G.
    const double y = f == 0 ? -(gap / 2.0 + r) : gap / 2.0 + r;
    const double x = f == 0 ? 0.0 : (f == 1 ? spread_m / 2.0 : -spread_m / 2.0);
    const int n = std::max(2, static_cast<int>(std::ceil((g.finger_length_m - 2.0 * r) / r)) + 1);
    for (int i = 0; i < n; ++i) {
      const double z = tip - (g.finger_length_m - 2.0 * r) * i / (n - 1);
      fingers.push_back({Eigen::Vector3d(x, y, z), r, kFingerA + f});
    }
  }
}

std::array<std::optional<double>, 3> SimCell::Impl::finger_contacts(
    int art, const Eigen::Isometry3d& T_B_G) const {
  std::array<std::optional<double>, 3> out{};
  const Articulation& a = arts[static_cast<std::size_t>(art)];
  const Eigen::Isometry3d T_G_A = T_B_G.inverse() * a.pose();
  const Eigen::Vector3d c = T_G_A * a.handle_center;
  const Eigen::Vector3d axis = T_G_A.linear().col(1);  // the bar runs along y_A
  const GripperSpec& g = scenario.tool.gripper;
  // The bar must run across the fingers' closing direction (within 35 degrees of x_G).
  if (std::abs(axis.x()) < std::cos(35.0 * M_PI / 180.0)) return out;
  for (int f = 0; f < 3; ++f) {
    const double x = f == 0 ? 0.0 : (f == 1 ? spread_m / 2.0 : -spread_m / 2.0);
    // Where the handle's axis crosses the finger's plane x = const.
    const double t = (x - c.x()) / axis.x();
    if (std::abs(t) > a.handle_length / 2.0 + g.finger_radius_m) continue;
    const Eigen::Vector3d p = c + t * axis;
    const double tip = 0.005 + g.finger_radius_m;
    if (p.z() > tip + a.handle_radius || p.z() < tip - kPadLength - a.handle_radius) continue;
    const double gap = f == 0 ? 2.0 * (a.handle_radius - p.y()) : 2.0 * (p.y() + a.handle_radius);
    if (gap <= 0.0 || gap > g.open_gap_m) continue;
    out[static_cast<std::size_t>(f)] = 255.0 * (1.0 - gap / g.open_gap_m);
  }
  return out;
}

SimCell::SimCell(const Scenario& scenario)
    : scenario_(scenario),
      impl_(std::make_unique<Impl>(scenario_)),
      gripper_(std::make_unique<RobotiqGripper>()) {
  impl_->build();
}

SimCell::~SimCell() = default;

std::vector<ArticulationState> SimCell::articulations() const {
  std::vector<ArticulationState> out;
  for (const auto& a : impl_->arts) {
    out.push_back({a.name, a.door, a.q, a.qd, a.lo, a.hi, a.pose(), a.rail_force});
  }
  return out;
}

std::vector<CellBox> SimCell::boxes() const {
  std::vector<CellBox> out;
  for (const Box& b : impl_->boxes) {
    CellBox c;
    c.name = b.name;
    c.kind = b.kind;
    c.articulation = b.art >= 0 ? impl_->arts[static_cast<std::size_t>(b.art)].name : "";
    c.pose = impl_->box_pose(b);
    c.size = 2.0 * b.half;
    c.appearance = b.appearance;
    out.push_back(c);
  }
  return out;
}

void SimCell::set_articulation_position(const std::string& name, double position) {
  for (auto& a : impl_->arts) {
    if (a.name == name) {
      a.q = std::clamp(position, a.lo, a.hi);
      a.qd = 0.0;
      return;
    }
  }
  throw std::invalid_argument("no drawer or door called \"" + name + "\"");
}

void SimCell::cycle(double dt, const kinematics::Joints& q, const Eigen::Isometry3d& T_B_F) {
  Impl& m = *impl_;
  report_.slipped = false;
  // Gripper: which handle the fingers would meet, then the fingers themselves.
  const Eigen::Isometry3d T_B_G = T_B_F * m.T_F_G;
  std::array<std::optional<double>, 3> contact{};
  int best = -1;
  int best_count = 0;
  if (m.grasped >= 0) {
    // The fingers stay on the handle while the grasp holds (their compliance is the coupling
    // spring); only a slip lets go.
    best = m.grasped;
    contact = m.finger_contacts(best, m.arts[static_cast<std::size_t>(best)].pose() * m.T_A_G0);
  } else if (!m.slip_lockout) {
    for (int i = 0; i < static_cast<int>(m.arts.size()); ++i) {
      const auto c = m.finger_contacts(i, T_B_G);
      const int n = static_cast<int>(
          std::count_if(c.begin(), c.end(), [](const auto& x) { return x.has_value(); }));
      if (n > best_count) {
        best_count = n;
        best = i;
        contact = c;
      }
    }
  }
  gripper_->step(dt, contact);
  m.finger_positions = gripper_->finger_positions();
  {
    // The scissor axis: basic mode's position (137) gives the specified spread, pinch mode's
    // (220) the pinch spread, and in between (and beyond, towards wide mode) linearly.
    const GripperSpec& g = scenario_.tool.gripper;
    const double per_count = (g.pinch_spread_m - g.finger_spread_m) / (220.0 - 137.0);
    m.spread_m = std::max(2.0 * g.finger_radius_m,
                          g.finger_spread_m + (gripper_->scissor_position() - 137.0) * per_count);
  }
  m.rebuild_fingers();
  if (m.slip_lockout && gripper_->output_bytes()[3] != m.slip_request) m.slip_lockout = false;
  if (m.grasped < 0 && best >= 0 && gripper_->holding_object()) {
    m.grasped = best;
    m.T_A_G0 = m.arts[static_cast<std::size_t>(best)].pose().inverse() * T_B_G;
  } else if (m.grasped >= 0 && !gripper_->holding_object()) {
    m.grasped = -1;
  }
  report_.grasping = m.grasped >= 0;
  report_.grasped = m.grasped >= 0 ? m.arts[static_cast<std::size_t>(m.grasped)].name : "";

  // Self-collision: camera and holder against the forearm.
  const auto frames = kinematics::joint_frames(scenario_.robot, q);
  const Eigen::Vector3d elbow = frames[2].translation();
  const Eigen::Vector3d wrist = frames[3].translation();
  report_.self_collision = false;
  report_.self_collision_part.clear();
  for (const Sphere& s : m.spheres) {
    if (s.part != kCamera && s.part != kHolder) continue;
    const Eigen::Vector3d p =
        T_B_F * (s.part == kCamera ? Eigen::Vector3d(m.T_F_C * s.local) : s.local);
    if (segment_distance(elbow, wrist, p) < s.r + kForearmRadius) {
      report_.self_collision = true;
      report_.self_collision_part = std::string(kPartNames[s.part]) + " / forearm";
      break;
    }
  }
}

void SimCell::step(double h, const Eigen::Isometry3d& T_B_F, const Eigen::Vector3d& v,
                   const Eigen::Vector3d& w) {
  Impl& m = *impl_;
  m.T_B_F = T_B_F;
  const Eigen::Vector3d flange = T_B_F.translation();
  Vector6d wrench = Vector6d::Zero();
  for (auto& a : m.arts) {
    a.generalized_force = 0.0;
    a.rail_force.setZero();
  }
  const auto add_robot_force = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& f) {
    wrench.head<3>() += f;
    wrench.tail<3>() += (p - flange).cross(f);
  };

  // --- contacts
  const SafetySpec& safety = scenario_.safety;
  report_.contact_force_n = 0.0;
  report_.contact_part.clear();
  const Eigen::Isometry3d T_B_G = T_B_F * m.T_F_G;
  const Eigen::Isometry3d T_B_C = T_B_F * m.T_F_C;
  std::vector<Impl::World>& world = m.world;
  world.clear();
  for (const Sphere& s : m.fingers) world.push_back({T_B_G * s.local, s.r, s.part});
  for (const Sphere& s : m.spheres) {
    const Eigen::Vector3d p =
        s.part == kBody ? T_B_G * s.local : (s.part == kCamera ? T_B_C * s.local : T_B_F * s.local);
    world.push_back({p, s.r, s.part});
  }
  // Broad phase: one sphere around the whole tool.
  Eigen::Vector3d tool_center = Eigen::Vector3d::Zero();
  for (const Impl::World& s : world) tool_center += s.p;
  tool_center /= static_cast<double>(world.size());
  double tool_radius = 0.0;
  for (const Impl::World& s : world)
    tool_radius = std::max(tool_radius, (s.p - tool_center).norm() + s.r);

  for (const Box& b : m.boxes) {
    const bool held = b.handle && b.art >= 0 && b.art == m.grasped;
    const Eigen::Isometry3d pose = m.box_pose(b);
    const double box_radius = b.half.norm();
    if ((pose.translation() - tool_center).norm() > tool_radius + box_radius) continue;
    const Eigen::Matrix3d r_inv = pose.linear().transpose();
    const Eigen::Vector3d origin = pose.translation();
    // The deepest sphere of each part against this box.
    std::array<double, kPartCount> deepest{};
    std::array<Eigen::Vector3d, kPartCount> at, normal;
    std::array<double, kPartCount> radius{};
    for (const Impl::World& s : world) {
      if (held && s.part <= kFingerC) continue;  // the grasp coupling holds the handle
      const Eigen::Vector3d rel = s.p - origin;
      if (rel.squaredNorm() > (box_radius + s.r) * (box_radius + s.r)) continue;
      Eigen::Vector3d n_local;
      const double pen = s.r - box_distance_local(b.half, r_inv * rel, n_local);
      const auto part = static_cast<std::size_t>(s.part);
      if (pen > deepest[part]) {
        deepest[part] = pen;
        at[part] = s.p;
        normal[part] = pose.linear() * n_local;
        radius[part] = s.r;
      }
    }
    for (std::size_t part = 0; part < kPartCount; ++part) {
      if (deepest[part] <= 0.0) continue;
      const Eigen::Vector3d contact_point =
          at[part] - normal[part] * (radius[part] - deepest[part]);
      Eigen::Vector3d v_env = Eigen::Vector3d::Zero();
      if (b.art >= 0) {
        const Articulation& a = m.arts[static_cast<std::size_t>(b.art)];
        v_env = a.j_linear(contact_point) * a.qd;
      }
      const Eigen::Vector3d v_robot = v + w.cross(contact_point - flange);
      const double vn = (v_robot - v_env).dot(normal[part]);
      const double magnitude = std::max(0.0, safety.contact_stiffness_n_per_m * deepest[part] -
                                                 safety.contact_damping_n_s_per_m * vn);
      const Eigen::Vector3d f = magnitude * normal[part];  // on the robot
      add_robot_force(contact_point, f);
      if (b.art >= 0) {
        Articulation& a = m.arts[static_cast<std::size_t>(b.art)];
        a.generalized_force += (-f).dot(a.j_linear(contact_point));
      }
      if (magnitude > report_.contact_force_n) {
        report_.contact_force_n = magnitude;
        report_.contact_part = std::string(kPartNames[part]) + " / " + b.name;
      }
    }
  }

  // --- grasp coupling
  report_.coupling_force_n = 0.0;
  if (m.grasped >= 0) {
    Articulation& a = m.arts[static_cast<std::size_t>(m.grasped)];
    const GripperSpec& g = scenario_.tool.gripper;
    const Eigen::Isometry3d want = a.pose() * m.T_A_G0;  // where the grasp holds the gripper
    const Eigen::Vector3d p = want.translation();
    const Eigen::Vector3d e_p = T_B_G.translation() - p;
    const Eigen::AngleAxisd e_aa(T_B_G.linear() * want.linear().transpose());
    const Eigen::Vector3d e_r = e_aa.angle() * e_aa.axis();
    const Eigen::Vector3d jl = a.j_linear(p);
    const Eigen::Vector3d ja = a.angular_axis();
    const Eigen::Vector3d v_g = v + w.cross(T_B_G.translation() - flange);
    const Eigen::Vector3d e_v = v_g - jl * a.qd;
    const Eigen::Vector3d e_w = w - ja * a.qd;
    const Eigen::Vector3d u = jl.normalized();
    const double kc = g.coupling_stiffness_n_per_m;
    const double k_series = kc * a.k_lateral / (kc + a.k_lateral);
    const Eigen::Vector3d e_ax = e_p.dot(u) * u;
    const Eigen::Vector3d e_lat = e_p - e_ax;
    const Eigen::Vector3d f_axial = -kc * e_ax - g.coupling_damping_n_s_per_m * e_v.dot(u) * u;
    const Eigen::Vector3d f_lateral =
        -k_series * e_lat - g.coupling_damping_n_s_per_m * (e_v - e_v.dot(u) * u);
    const double krc = g.coupling_rotational_stiffness_nm_per_rad;
    const double kr_series = krc * a.k_rotational / (krc + a.k_rotational);
    Eigen::Vector3d torque;
    if (a.door) {
      const Eigen::Vector3d ua = ja.normalized();
      const Eigen::Vector3d r_ax = e_r.dot(ua) * ua;
      torque =
          -krc * r_ax - kr_series * (e_r - r_ax) - g.coupling_rotational_damping_nm_s_per_rad * e_w;
    } else {
      torque = -kr_series * e_r - g.coupling_rotational_damping_nm_s_per_rad * e_w;
    }
    const Eigen::Vector3d f = f_axial + f_lateral;  // on the gripper
    add_robot_force(T_B_G.translation(), f);
    wrench.tail<3>() += torque;
    a.generalized_force += (-f).dot(jl) + (-torque).dot(ja);
    a.rail_force = -f_lateral;
    report_.coupling_force_n = f.norm();
    if (f.norm() > g.grip_limit_n) {
      // Pulled out of the fingers: the grasp is lost.
      m.grasped = -1;
      m.slip_lockout = true;
      m.slip_request = gripper_->output_bytes()[3];
      gripper_->release_object();
      report_.slipped = true;
      report_.grasping = false;
      report_.grasped.clear();
    }
  }

  // --- articulation dynamics (semi-implicit Euler, Coulomb friction with sticking, inelastic
  // end stops that take whatever load pushes into them)
  for (auto& a : m.arts) {
    const double force = a.generalized_force - a.viscous * a.qd;
    const double friction = a.coulomb + kRailFrictionCoefficient * a.rail_force.norm();
    const bool at_lo = a.q <= a.lo && force <= 0.0;
    const bool at_hi = a.q >= a.hi && force >= 0.0;
    if ((std::abs(a.qd) < kStickSpeed && std::abs(force) <= friction) || at_lo || at_hi) {
      a.qd = 0.0;
    } else {
      const double dir =
          std::abs(a.qd) >= kStickSpeed ? (a.qd > 0.0 ? 1.0 : -1.0) : (force > 0.0 ? 1.0 : -1.0);
      const double before = a.qd;
      a.qd += h * (force - friction * dir) / a.inertia;
      // Friction stops the motion; it does not reverse it.
      if (before != 0.0 && (before > 0.0) != (a.qd > 0.0) && std::abs(force) <= friction) {
        a.qd = 0.0;
      }
    }
    a.q += h * a.qd;
    if (a.q < a.lo) {
      a.q = a.lo;
      a.qd = std::max(0.0, a.qd);
    } else if (a.q > a.hi) {
      a.q = a.hi;
      a.qd = std::min(0.0, a.qd);
    }
  }
  report_.flange_wrench = wrench;
}

void SimCell::advance_sensor(double dt, const Eigen::Isometry3d& T_B_F) {
  Impl& m = *impl_;
  const FtSensorSpec& s = scenario_.tool.ft_sensor;
  const Eigen::Isometry3d T_B_S = T_B_F * m.T_F_S;
  const Eigen::Vector3d p_s = T_B_S.translation();
  // External wrench on the tool about the sensor's origin, plus the tool's weight.
  Eigen::Vector3d f = report_.flange_wrench.head<3>();
  Eigen::Vector3d t = report_.flange_wrench.tail<3>() - (p_s - T_B_F.translation()).cross(f);
  const Eigen::Vector3d weight(0.0, 0.0, -scenario_.tool.payload_kg * kGravity);
  const Eigen::Vector3d cog = T_B_F * scenario_.tool.payload_cog_m;
  f += weight;
  t += (cog - p_s).cross(weight);
  const Eigen::Matrix3d r_sb = T_B_S.linear().transpose();
  Vector6d reading;
  reading.head<3>() = r_sb * f;
  reading.tail<3>() = r_sb * t;
  // Correlated noise: AR(1) whose lag-1 correlation at 100 Hz is the calibrated one.
  Vector6d sigma;
  sigma << s.noise_force_n, s.noise_torque_nm;
  for (int i = 0; i < 6; ++i) {
    const double phi = std::pow(s.noise_correlation_100hz[i], dt / 0.01);
    const double gain = std::sqrt(std::max(0.0, 1.0 - phi * phi));
    const double e = m.unit();
    m.noise[i] = m.noise_started ? phi * m.noise[i] + gain * sigma[i] * e : sigma[i] * e;
    const double rate = i < 3 ? s.drift_force_n_per_s : s.drift_torque_nm_per_s;
    if (rate > 0.0) m.drift[i] += rate * std::sqrt(dt) * m.unit();
  }
  m.noise_started = true;
  Vector6d bias;
  bias << s.bias_force_n, s.bias_torque_nm;
  sensor_reading_ = reading + bias + m.drift + m.noise;
  const double a = sensor_started_ ? dt / (0.1 + dt) : 1.0;
  sensor_filtered_ += a * (sensor_reading_ - sensor_filtered_);
  sensor_started_ = true;
}

Vector6d SimCell::payload_wrench(const Eigen::Isometry3d& T_B_F, double mass_kg,
                                 const Eigen::Vector3d& cog_m) const {
  const Eigen::Isometry3d T_B_S = T_B_F * impl_->T_F_S;
  const Eigen::Vector3d weight(0.0, 0.0, -mass_kg * kGravity);
  const Eigen::Vector3d arm = T_B_F * cog_m - T_B_S.translation();
  const Eigen::Matrix3d r_sb = T_B_S.linear().transpose();
  Vector6d out;
  out.head<3>() = r_sb * weight;
  out.tail<3>() = r_sb * arm.cross(weight);
  return out;
}

Vector6d SimCell::sensor_to_tcp(const Eigen::Isometry3d& T_B_F, const Eigen::Isometry3d& T_F_TCP,
                                const Vector6d& sensor) const {
  const Eigen::Isometry3d T_B_S = T_B_F * impl_->T_F_S;
  const Eigen::Vector3d f = T_B_S.linear() * sensor.head<3>();
  const Eigen::Vector3d t_s = T_B_S.linear() * sensor.tail<3>();
  const Eigen::Vector3d p_tcp = (T_B_F * T_F_TCP).translation();
  Vector6d out;
  out.head<3>() = f;
  out.tail<3>() = t_s + (T_B_S.translation() - p_tcp).cross(f);
  return out;
}

}  // namespace drawerbench::sim
