#include "core/sim/scenario.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "core/common/input_error.hpp"
#include "core/geometry/pose_json.hpp"
#include "core/sim/builtin_scenarios.hpp"

namespace drawerbench::sim {

using nlohmann::json;

namespace {

// ---- random values ------------------------------------------------------------------------

// Our own draws (std:: distributions differ between standard libraries; a seed must give the
// same cell everywhere).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : gen_(seed) {}
  double uniform01() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  double normal() {
    // Box-Muller; u1 in (0, 1].
    const double u1 = 1.0 - uniform01();
    const double u2 = uniform01();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 gen_;
};

bool is_random_spec(const json& v) {
  return v.is_object() && (v.contains("uniform") || v.contains("normal"));
}

double draw_value(const json& spec, const JsonContext& ctx, Draw& draw) {
  reject_unknown_members(spec, {"uniform", "normal", "min", "max"}, ctx);
  if (spec.contains("uniform") && spec.contains("normal")) {
    ctx.fail("both \"uniform\" and \"normal\" given", "use one of them");
  }
  double v = 0.0;
  if (spec.contains("uniform")) {
    const auto r = read_finite_array(spec["uniform"], 2, ctx.member("uniform"));
    if (!(r[0] <= r[1])) {
      ctx.member("uniform").fail(
          "lower bound " + std::to_string(r[0]) + " above upper bound " + std::to_string(r[1]),
          "write [lo, hi] with lo <= hi");
    }
    v = r[0] + (r[1] - r[0]) * draw.uniform01();
  } else {
    const auto r = read_finite_array(spec["normal"], 2, ctx.member("normal"));
    if (r[1] < 0.0) ctx.member("normal").fail("negative standard deviation", "write [mean, std]");
    v = r[0] + r[1] * draw.normal();
  }
  if (spec.contains("min")) v = std::max(v, read_finite_number(spec["min"], ctx.member("min")));
  if (spec.contains("max")) v = std::min(v, read_finite_number(spec["max"], ctx.member("max")));
  return v;
}

// Replaces every random spec by a drawn number, in document order (object keys sorted).
void resolve_random(json& v, const JsonContext& ctx, Draw& draw) {
  if (is_random_spec(v)) {
    v = draw_value(v, ctx, draw);
  } else if (v.is_object()) {
    for (auto& [key, child] : v.items()) resolve_random(child, ctx.member(key), draw);
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) resolve_random(v[i], ctx.element(i), draw);
  }
}

// ---- field readers ------------------------------------------------------------------------

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
};
constexpr Range kPositive{0.0, std::numeric_limits<double>::infinity(), true};
constexpr Range kNonNegative{0.0, std::numeric_limits<double>::infinity(), false};

double in_range(double v, const Range& r, const JsonContext& ctx, const char* unit) {
  const bool low = r.lo_open ? !(v > r.lo) : !(v >= r.lo);
  if (low || v > r.hi) {
    std::string want;
    if (r.lo_open && r.lo == 0.0 && std::isinf(r.hi)) {
      want = "a positive value";
    } else if (r.lo == 0.0 && std::isinf(r.hi)) {
      want = "a value >= 0";
    } else {
      want = "a value in [" + std::to_string(r.lo) + ", " + std::to_string(r.hi) + "]";
    }
    ctx.fail(std::to_string(v) + " " + unit + " is out of range", "use " + want);
  }
  return v;
}

void number(const json& obj, std::string_view key, const JsonContext& ctx, double& out,
            const Range& r = {}, const char* unit = "") {
  auto it = obj.find(key);
  if (it == obj.end()) return;  // keep the default
  out = in_range(read_finite_number(*it, ctx.member(key)), r, ctx.member(key), unit);
}

void required_number(const json& obj, std::string_view key, const JsonContext& ctx, double& out,
                     const Range& r = {}, const char* unit = "") {
  require_member(obj, key, ctx);
  number(obj, key, ctx, out, r, unit);
}

template <int N>
void vector_field(const json& obj, std::string_view key, const JsonContext& ctx,
                  Eigen::Matrix<double, N, 1>& out, const Range& r = {}) {
  auto it = obj.find(key);
  if (it == obj.end()) return;
  const auto v = read_finite_array(*it, N, ctx.member(key));
  for (int i = 0; i < N; ++i) {
    out[i] = in_range(v[static_cast<std::size_t>(i)], r,
                      ctx.member(key).element(static_cast<std::size_t>(i)), "");
  }
}

void pose_field(const json& obj, std::string_view key, const JsonContext& ctx,
                Eigen::Isometry3d& out) {
  auto it = obj.find(key);
  if (it == obj.end()) return;
  out = geometry::transform_from_json(*it, ctx.member(key));
}

std::string name_field(const json& obj, const JsonContext& ctx, const std::string& fallback) {
  auto it = obj.find("name");
  if (it == obj.end()) return fallback;
  std::string n = read_string(*it, ctx.member("name"));
  if (n.empty()) ctx.member("name").fail("must not be empty", "give it a name or leave it out");
  return n;
}

const json& array_member(const json& obj, std::string_view key, const JsonContext& ctx) {
  static const json kEmpty = json::array();
  auto it = obj.find(key);
  if (it == obj.end()) return kEmpty;
  if (!it->is_array()) {
    ctx.member(key).fail("expected an array, got " + describe_json_value(*it));
  }
  return *it;
}

// "color": [r, g, b] in 0..1 and "ir_reflectivity" in 0..1, both optional.
void read_appearance(const json& v, const JsonContext& ctx, Appearance& a) {
  vector_field<3>(v, "color", ctx, a.color, {0.0, 1.0});
  number(v, "ir_reflectivity", ctx, a.ir_reflectivity, {0.0, 1.0}, "");
}

// A file named by a field, resolved against the scenario file's directory; it must exist.
std::filesystem::path existing_file(const json& obj, std::string_view key, const JsonContext& ctx,
                                    const std::string& source, const char* what) {
  std::filesystem::path path = read_string(require_member(obj, key, ctx), ctx.member(key));
  if (path.is_relative()) {
    const std::filesystem::path base = std::filesystem::path(source).parent_path();
    if (std::filesystem::exists(base / path)) path = base / path;
  }
  if (!std::filesystem::exists(path)) {
    ctx.member(key).fail(
        "no such file " + path.string(),
        std::string("give the ") + what + " file's path relative to the scenario file");
  }
  return path;
}

HandleSpec read_handle(const json& v, const JsonContext& ctx) {
  HandleSpec h;
  reject_unknown_members(
      v, {"shape", "length_m", "diameter_m", "standoff_m", "offset_m", "color", "ir_reflectivity"},
      ctx);
  read_appearance(v, ctx, h.appearance);
  if (v.contains("shape")) {
    const std::string s = read_string(v["shape"], ctx.member("shape"));
    if (s == "bar") {
      h.shape = HandleSpec::Shape::kBar;
    } else if (s == "knob") {
      h.shape = HandleSpec::Shape::kKnob;
      h.length_m = 0.03;
    } else {
      ctx.member("shape").fail("unknown handle shape \"" + s + "\"", "use \"bar\" or \"knob\"");
    }
  }
  number(v, "length_m", ctx, h.length_m, kPositive, "m");
  number(v, "diameter_m", ctx, h.diameter_m, {0.003, 0.06}, "m");
  number(v, "standoff_m", ctx, h.standoff_m, {0.0, 0.15}, "m");
  if (h.standoff_m < h.diameter_m / 2.0) {
    ctx.member("standoff_m")
        .fail("standoff " + std::to_string(h.standoff_m) + " m puts the handle into the front",
              "use at least half the diameter (" + std::to_string(h.diameter_m / 2.0) + " m)");
  }
  vector_field<2>(v, "offset_m", ctx, h.offset_m);
  return h;
}

// The handle must sit on its front.
void check_handle_on_front(const HandleSpec& h, double width, double height,
                           const JsonContext& ctx) {
  const double half_len = h.shape == HandleSpec::Shape::kBar ? h.length_m / 2.0 : h.length_m / 2;
  if (std::abs(h.offset_m.x()) + half_len > width / 2.0 + 1e-9 ||
      std::abs(h.offset_m.y()) > height / 2.0) {
    ctx.member("handle")
        .member("offset_m")
        .fail("the handle does not fit on the front (" + std::to_string(width) + " x " +
                  std::to_string(height) + " m)",
              "move it inwards or shorten it");
  }
}

DrawerSpec read_drawer(const json& v, const JsonContext& ctx, std::size_t index,
                       const Eigen::Vector3d& cabinet) {
  DrawerSpec d;
  reject_unknown_members(v,
                         {"name", "center_m", "width_m", "height_m", "front_thickness_m", "depth_m",
                          "travel_m", "mass_kg", "coulomb_friction_n", "viscous_friction_n_s_per_m",
                          "rail_lateral_stiffness_n_per_m", "rail_rotational_stiffness_nm_per_rad",
                          "initial_opening_m", "handle"},
                         ctx);
  d.name = name_field(v, ctx, "drawer" + std::to_string(index));
  vector_field<2>(v, "center_m", ctx, d.center_m);
  required_number(v, "width_m", ctx, d.width_m, kPositive, "m");
  required_number(v, "height_m", ctx, d.height_m, kPositive, "m");
  number(v, "front_thickness_m", ctx, d.front_thickness_m, {0.003, 0.06}, "m");
  number(v, "depth_m", ctx, d.depth_m, kPositive, "m");
  number(v, "travel_m", ctx, d.travel_m, kPositive, "m");
  number(v, "mass_kg", ctx, d.mass_kg, {0.05, 200.0}, "kg");
  number(v, "coulomb_friction_n", ctx, d.coulomb_friction_n, kNonNegative, "N");
  number(v, "viscous_friction_n_s_per_m", ctx, d.viscous_friction_n_s_per_m, kNonNegative, "N s/m");
  number(v, "rail_lateral_stiffness_n_per_m", ctx, d.rail_lateral_stiffness_n_per_m, {100.0, 1e7},
         "N/m");
  number(v, "rail_rotational_stiffness_nm_per_rad", ctx, d.rail_rotational_stiffness_nm_per_rad,
         {1.0, 1e6}, "N m/rad");
  number(v, "initial_opening_m", ctx, d.initial_opening_m, kNonNegative, "m");
  if (d.travel_m > d.depth_m) {
    ctx.member("travel_m")
        .fail("travel " + std::to_string(d.travel_m) + " m exceeds the depth " +
                  std::to_string(d.depth_m) + " m",
              "a drawer cannot leave its rails: travel <= depth");
  }
  if (d.depth_m > cabinet.x() + 1e-9) {
    ctx.member("depth_m").fail(
        "the drawer is deeper than its cabinet (" + std::to_string(cabinet.x()) + " m)",
        "reduce depth_m or enlarge the cabinet's size_m[0]");
  }
  if (d.initial_opening_m > d.travel_m) {
    ctx.member("initial_opening_m")
        .fail("opening beyond the travel (" + std::to_string(d.travel_m) + " m)",
              "use a value in [0, travel_m]");
  }
  if (std::abs(d.center_m.x()) + d.width_m / 2.0 > cabinet.y() / 2.0 + 1e-9 ||
      std::abs(d.center_m.y()) + d.height_m / 2.0 > cabinet.z() / 2.0 + 1e-9) {
    ctx.member("center_m")
        .fail("the front does not fit on the cabinet's face",
              "check center_m, width_m, height_m against the cabinet's size_m");
  }
  if (v.contains("handle")) d.handle = read_handle(v["handle"], ctx.member("handle"));
  check_handle_on_front(d.handle, d.width_m, d.height_m, ctx);
  return d;
}

DoorSpec read_door(const json& v, const JsonContext& ctx, std::size_t index,
                   const Eigen::Vector3d& cabinet) {
  DoorSpec d;
  reject_unknown_members(
      v,
      {"name", "hinge", "center_m", "width_m", "height_m", "thickness_m", "range_rad", "mass_kg",
       "coulomb_friction_nm", "viscous_friction_nm_s_per_rad", "hinge_stiffness_n_per_m",
       "hinge_rotational_stiffness_nm_per_rad", "initial_angle_rad", "handle", "color",
       "ir_reflectivity"},
      ctx);
  read_appearance(v, ctx, d.appearance);
  d.name = name_field(v, ctx, "door" + std::to_string(index));
  const std::string hinge = read_string(require_member(v, "hinge", ctx), ctx.member("hinge"));
  if (hinge == "left") {
    d.hinge = DoorSpec::Hinge::kLeft;
  } else if (hinge == "right") {
    d.hinge = DoorSpec::Hinge::kRight;
  } else {
    ctx.member("hinge").fail("unknown hinge side \"" + hinge + "\"",
                             "use \"left\" or \"right\" (as seen from the front)");
  }
  vector_field<2>(v, "center_m", ctx, d.center_m);
  required_number(v, "width_m", ctx, d.width_m, kPositive, "m");
  required_number(v, "height_m", ctx, d.height_m, kPositive, "m");
  number(v, "thickness_m", ctx, d.thickness_m, {0.003, 0.06}, "m");
  if (v.contains("range_rad")) {
    const auto r = read_finite_array(v["range_rad"], 2, ctx.member("range_rad"));
    if (!(r[0] < r[1]) || r[0] < 0.0 || r[1] > M_PI) {
      ctx.member("range_rad")
          .fail("range [" + std::to_string(r[0]) + ", " + std::to_string(r[1]) +
                    "] rad is not usable",
                "use [min, max] with 0 <= min < max <= pi");
    }
    d.min_angle_rad = r[0];
    d.max_angle_rad = r[1];
  }
  number(v, "mass_kg", ctx, d.mass_kg, {0.05, 200.0}, "kg");
  number(v, "coulomb_friction_nm", ctx, d.coulomb_friction_nm, kNonNegative, "N m");
  number(v, "viscous_friction_nm_s_per_rad", ctx, d.viscous_friction_nm_s_per_rad, kNonNegative,
         "N m s/rad");
  number(v, "hinge_stiffness_n_per_m", ctx, d.hinge_stiffness_n_per_m, {100.0, 1e8}, "N/m");
  number(v, "hinge_rotational_stiffness_nm_per_rad", ctx, d.hinge_rotational_stiffness_nm_per_rad,
         {1.0, 1e7}, "N m/rad");
  d.initial_angle_rad = d.min_angle_rad;
  number(v, "initial_angle_rad", ctx, d.initial_angle_rad, {d.min_angle_rad, d.max_angle_rad},
         "rad");
  if (std::abs(d.center_m.x()) + d.width_m / 2.0 > cabinet.y() / 2.0 + 1e-9 ||
      std::abs(d.center_m.y()) + d.height_m / 2.0 > cabinet.z() / 2.0 + 1e-9) {
    ctx.member("center_m")
        .fail("the door does not fit on the cabinet's face",
              "check center_m, width_m, height_m against the cabinet's size_m");
  }
  if (v.contains("handle")) d.handle = read_handle(v["handle"], ctx.member("handle"));
  check_handle_on_front(d.handle, d.width_m, d.height_m, ctx);
  return d;
}

CabinetSpec read_cabinet(const json& v, const JsonContext& ctx, std::size_t index) {
  CabinetSpec c;
  reject_unknown_members(
      v, {"name", "pose", "size_m", "drawers", "doors", "color", "ir_reflectivity"}, ctx);
  read_appearance(v, ctx, c.appearance);
  c.name = name_field(v, ctx, "cabinet" + std::to_string(index));
  require_member(v, "pose", ctx);
  pose_field(v, "pose", ctx, c.pose);
  require_member(v, "size_m", ctx);
  vector_field<3>(v, "size_m", ctx, c.size_m, kPositive);
  const json& drawers = array_member(v, "drawers", ctx);
  for (std::size_t i = 0; i < drawers.size(); ++i) {
    c.drawers.push_back(read_drawer(require_object(drawers[i], ctx.member("drawers").element(i)),
                                    ctx.member("drawers").element(i), i, c.size_m));
  }
  const json& doors = array_member(v, "doors", ctx);
  for (std::size_t i = 0; i < doors.size(); ++i) {
    c.doors.push_back(read_door(require_object(doors[i], ctx.member("doors").element(i)),
                                ctx.member("doors").element(i), i, c.size_m));
  }
  return c;
}

void read_ft_sensor(const json& v, const JsonContext& ctx, FtSensorSpec& s) {
  reject_unknown_members(
      v,
      {"mount", "noise_force_n", "noise_torque_nm", "noise_correlation_100hz", "bias_force_n",
       "bias_torque_nm", "drift_force_n_per_s", "drift_torque_nm_per_s"},
      ctx);
  pose_field(v, "mount", ctx, s.mount);
  vector_field<3>(v, "noise_force_n", ctx, s.noise_force_n, kNonNegative);
  vector_field<3>(v, "noise_torque_nm", ctx, s.noise_torque_nm, kNonNegative);
  vector_field<6>(v, "noise_correlation_100hz", ctx, s.noise_correlation_100hz, {0.0, 0.99});
  vector_field<3>(v, "bias_force_n", ctx, s.bias_force_n);
  vector_field<3>(v, "bias_torque_nm", ctx, s.bias_torque_nm);
  number(v, "drift_force_n_per_s", ctx, s.drift_force_n_per_s, kNonNegative, "N/s");
  number(v, "drift_torque_nm_per_s", ctx, s.drift_torque_nm_per_s, kNonNegative, "N m/s");
}

void read_gripper(const json& v, const JsonContext& ctx, GripperSpec& g) {
  reject_unknown_members(
      v,
      {"open_gap_m", "finger_radius_m", "finger_length_m", "finger_spread_m", "pinch_spread_m",
       "coupling_stiffness_n_per_m", "coupling_damping_n_s_per_m",
       "coupling_rotational_stiffness_nm_per_rad", "coupling_rotational_damping_nm_s_per_rad",
       "grip_limit_n", "body_size_m"},
      ctx);
  number(v, "open_gap_m", ctx, g.open_gap_m, {0.02, 0.4}, "m");
  number(v, "finger_radius_m", ctx, g.finger_radius_m, {0.002, 0.05}, "m");
  number(v, "finger_length_m", ctx, g.finger_length_m, {0.01, 0.3}, "m");
  number(v, "finger_spread_m", ctx, g.finger_spread_m, {0.0, 0.2}, "m");
  number(v, "pinch_spread_m", ctx, g.pinch_spread_m, {0.0, 0.2}, "m");
  number(v, "coupling_stiffness_n_per_m", ctx, g.coupling_stiffness_n_per_m, {100.0, 1e6}, "N/m");
  number(v, "coupling_damping_n_s_per_m", ctx, g.coupling_damping_n_s_per_m, kNonNegative, "N s/m");
  number(v, "coupling_rotational_stiffness_nm_per_rad", ctx,
         g.coupling_rotational_stiffness_nm_per_rad, {0.1, 1e5}, "N m/rad");
  number(v, "coupling_rotational_damping_nm_s_per_rad", ctx,
         g.coupling_rotational_damping_nm_s_per_rad, kNonNegative, "N m s/rad");
  number(v, "grip_limit_n", ctx, g.grip_limit_n, kPositive, "N");
  vector_field<3>(v, "body_size_m", ctx, g.body_size_m, kPositive);
}

void read_tool(const json& v, const JsonContext& ctx, ToolSpec& t) {
  reject_unknown_members(v,
                         {"gripper_mount", "camera_mount", "camera_size_m", "holder_size_m",
                          "payload_kg", "payload_cog_m", "ft_sensor", "gripper"},
                         ctx);
  pose_field(v, "gripper_mount", ctx, t.gripper_mount);
  pose_field(v, "camera_mount", ctx, t.camera_mount);
  vector_field<3>(v, "camera_size_m", ctx, t.camera_size_m, kPositive);
  vector_field<3>(v, "holder_size_m", ctx, t.holder_size_m, kPositive);
  number(v, "payload_kg", ctx, t.payload_kg, {0.0, 20.0}, "kg");
  vector_field<3>(v, "payload_cog_m", ctx, t.payload_cog_m);
  if (v.contains("ft_sensor")) {
    read_ft_sensor(require_object(v["ft_sensor"], ctx.member("ft_sensor")), ctx.member("ft_sensor"),
                   t.ft_sensor);
  }
  if (v.contains("gripper")) {
    read_gripper(require_object(v["gripper"], ctx.member("gripper")), ctx.member("gripper"),
                 t.gripper);
  }
}

// The thesis's tool: gripper 0.28 m along z_F, rotated -135 deg about z_F (thesis eq. 3-2..3-4),
// camera above the gripper looking along z_F.
ToolSpec default_tool() {
  ToolSpec t;
  t.gripper_mount = Eigen::Translation3d(0.0, 0.0, 0.28) *
                    Eigen::AngleAxisd(-3.0 * M_PI / 4.0, Eigen::Vector3d::UnitZ());
  // The camera above the gripper (8.5 cm along -y_G), image axes aligned with the gripper's.
  t.camera_mount = Eigen::Translation3d(-0.0601, 0.0601, 0.06) *
                   Eigen::AngleAxisd(-3.0 * M_PI / 4.0, Eigen::Vector3d::UnitZ());
  t.ft_sensor.mount = Eigen::Translation3d(0.0, 0.0, 0.0375) * Eigen::Isometry3d::Identity();
  return t;
}

}  // namespace

Scenario empty_scenario(const std::string& robot_name) {
  Scenario s;
  s.robot = kinematics::builtin_robot_model(robot_name);
  s.tool = default_tool();
  s.source = "built-in empty cell";
  return s;
}

Scenario scenario_from_json(const json& original, const std::string& source,
                            std::optional<std::uint64_t> seed_override) {
  const JsonContext ctx(source);
  require_object(original, ctx);
  reject_unknown_members(original,
                         {"format", "version", "name", "description", "seed", "robot", "tool",
                          "safety", "cabinets", "obstacles", "boards", "models", "meshes"},
                         ctx);
  if (original.contains("format") &&
      read_string(original["format"], ctx.member("format")) != "drawerbench-scenario") {
    ctx.member("format").fail("not a DrawerBench scenario",
                              "use \"drawerbench-scenario\" or leave the field out");
  }
  if (original.contains("version")) {
    const auto& ver = original["version"];
    if (!ver.is_number_integer() || ver.get<std::int64_t>() != 1) {
      ctx.member("version").fail("unsupported version " + ver.dump(),
                                 "this DrawerBench reads version 1");
    }
  }
  Scenario s;
  s.source = source;
  if (original.contains("seed")) {
    const auto& sv = original["seed"];
    if (!sv.is_number_unsigned() && !(sv.is_number_integer() && sv.get<std::int64_t>() >= 0)) {
      ctx.member("seed").fail("expected a non-negative integer, got " + describe_json_value(sv));
    }
    s.seed = sv.get<std::uint64_t>();
  }
  if (seed_override) s.seed = *seed_override;
  json doc = original;
  Draw draw(s.seed);
  resolve_random(doc, ctx, draw);

  if (doc.contains("name")) s.name = read_string(doc["name"], ctx.member("name"));
  if (doc.contains("description")) {
    s.description = read_string(doc["description"], ctx.member("description"));
  }

  // Robot.
  const JsonContext rctx = ctx.member("robot");
  std::string robot_name = "ur5";
  if (doc.contains("robot")) {
    const json& r = require_object(doc["robot"], rctx);
    reject_unknown_members(r, {"model", "model_file", "base_pose", "initial_q", "recording_q"},
                           rctx);
    if (r.contains("model") && r.contains("model_file")) {
      rctx.fail("both \"model\" and \"model_file\" given", "use one of them");
    }
    if (r.contains("model")) {
      robot_name = read_string(r["model"], rctx.member("model"));
      const auto names = kinematics::builtin_robot_names();
      if (std::find(names.begin(), names.end(), robot_name) == names.end()) {
        std::string list;
        for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
        rctx.member("model").fail("unknown robot model \"" + robot_name + "\"",
                                  "use one of: " + list + ", or \"model_file\"");
      }
    }
    s.robot =
        r.contains("model_file")
            ? kinematics::load_robot_model(read_string(r["model_file"], rctx.member("model_file")))
            : kinematics::builtin_robot_model(robot_name);
    pose_field(r, "base_pose", rctx, s.base_pose);
    for (const char* key : {"initial_q", "recording_q"}) {
      if (!r.contains(key)) continue;
      const auto q = read_finite_array(r[key], 6, rctx.member(key));
      kinematics::Joints j{};
      for (std::size_t i = 0; i < 6; ++i) j[i] = q[i];
      const int bad = kinematics::first_joint_outside_limits(s.robot, j);
      if (bad >= 0) {
        rctx.member(key)
            .element(static_cast<std::size_t>(bad))
            .fail(std::to_string(j[static_cast<std::size_t>(bad)]) +
                      " rad is outside the joint's limits",
                  "use a value within the robot model's joint_limits");
      }
      (std::string(key) == "initial_q" ? s.initial_q : s.recording_q) = j;
    }
  } else {
    s.robot = kinematics::builtin_robot_model(robot_name);
  }

  s.tool = default_tool();
  if (doc.contains("tool")) {
    read_tool(require_object(doc["tool"], ctx.member("tool")), ctx.member("tool"), s.tool);
  }
  if (doc.contains("safety")) {
    const JsonContext sctx = ctx.member("safety");
    const json& v = require_object(doc["safety"], sctx);
    reject_unknown_members(
        v, {"force_limit_n", "contact_stiffness_n_per_m", "contact_damping_n_s_per_m"}, sctx);
    number(v, "force_limit_n", sctx, s.safety.force_limit_n, {50.0, 250.0}, "N");
    number(v, "contact_stiffness_n_per_m", sctx, s.safety.contact_stiffness_n_per_m, {1000.0, 1e7},
           "N/m");
    number(v, "contact_damping_n_s_per_m", sctx, s.safety.contact_damping_n_s_per_m, kNonNegative,
           "N s/m");
  }

  const json& cabinets = array_member(doc, "cabinets", ctx);
  for (std::size_t i = 0; i < cabinets.size(); ++i) {
    const JsonContext cctx = ctx.member("cabinets").element(i);
    s.cabinets.push_back(read_cabinet(require_object(cabinets[i], cctx), cctx, i));
  }
  const json& obstacles = array_member(doc, "obstacles", ctx);
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const JsonContext octx = ctx.member("obstacles").element(i);
    const json& o = require_object(obstacles[i], octx);
    reject_unknown_members(o, {"name", "pose", "size_m", "color", "ir_reflectivity"}, octx);
    ObstacleSpec ob;
    read_appearance(o, octx, ob.appearance);
    ob.name = name_field(o, octx, "obstacle" + std::to_string(i));
    require_member(o, "pose", octx);
    pose_field(o, "pose", octx, ob.pose);
    require_member(o, "size_m", octx);
    vector_field<3>(o, "size_m", octx, ob.size_m, kPositive);
    s.obstacles.push_back(ob);
  }
  const json& boards = array_member(doc, "boards", ctx);
  for (std::size_t i = 0; i < boards.size(); ++i) {
    const JsonContext bctx = ctx.member("boards").element(i);
    const json& b = require_object(boards[i], bctx);
    reject_unknown_members(
        b, {"name", "type", "squares", "square_m", "marker_m", "dictionary", "pose"}, bctx);
    BoardSpec board;
    board.name = name_field(b, bctx, "board" + std::to_string(i));
    const std::string type = read_string(require_member(b, "type", bctx), bctx.member("type"));
    if (type == "charuco") {
      board.type = BoardSpec::Type::kCharuco;
    } else if (type == "chessboard") {
      board.type = BoardSpec::Type::kChessboard;
    } else {
      bctx.member("type").fail("unknown board type \"" + type + "\"",
                               "use \"charuco\" or \"chessboard\"");
    }
    if (b.contains("squares")) {
      const auto sq = read_finite_array(b["squares"], 2, bctx.member("squares"));
      for (std::size_t k = 0; k < 2; ++k) {
        if (sq[k] < 3 || sq[k] > 50 || sq[k] != std::floor(sq[k])) {
          bctx.member("squares").element(k).fail(std::to_string(sq[k]) + " squares",
                                                 "use a whole number in 3..50");
        }
      }
      board.squares_x = static_cast<int>(sq[0]);
      board.squares_y = static_cast<int>(sq[1]);
    }
    number(b, "square_m", bctx, board.square_m, {0.005, 0.5}, "m");
    number(b, "marker_m", bctx, board.marker_m, {0.003, 0.5}, "m");
    if (board.type == BoardSpec::Type::kCharuco && board.marker_m >= board.square_m) {
      bctx.member("marker_m")
          .fail("the marker must be smaller than its square", "use e.g. 0.75 x square_m");
    }
    if (b.contains("dictionary")) {
      board.dictionary = read_string(b["dictionary"], bctx.member("dictionary"));
    }
    require_member(b, "pose", bctx);
    pose_field(b, "pose", bctx, board.pose);
    s.boards.push_back(board);
  }
  const json& models = array_member(doc, "models", ctx);
  for (std::size_t i = 0; i < models.size(); ++i) {
    const JsonContext mctx = ctx.member("models").element(i);
    const json& mj = require_object(models[i], mctx);
    reject_unknown_members(mj, {"name", "urdf", "scale", "pose", "joints"}, mctx);
    ModelSpec m;
    m.name = name_field(mj, mctx, "model" + std::to_string(i));
    m.urdf = existing_file(mj, "urdf", mctx, source, "URDF");
    number(mj, "scale", mctx, m.scale, kPositive, "");
    require_member(mj, "pose", mctx);
    pose_field(mj, "pose", mctx, m.pose);
    if (mj.contains("joints")) {
      const json& js = require_object(mj["joints"], mctx.member("joints"));
      for (const auto& [jn, jv] : js.items()) {
        m.joints.emplace_back(jn, read_finite_number(jv, mctx.member("joints").member(jn)));
      }
    }
    s.models.push_back(m);
  }
  const json& meshes = array_member(doc, "meshes", ctx);
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const JsonContext mctx = ctx.member("meshes").element(i);
    const json& mj = require_object(meshes[i], mctx);
    reject_unknown_members(mj, {"name", "obj", "scale", "pose", "color", "ir_reflectivity"}, mctx);
    MeshSpec m;
    m.name = name_field(mj, mctx, "mesh" + std::to_string(i));
    m.obj = existing_file(mj, "obj", mctx, source, "OBJ");
    number(mj, "scale", mctx, m.scale, kPositive, "");
    require_member(mj, "pose", mctx);
    pose_field(mj, "pose", mctx, m.pose);
    read_appearance(mj, mctx, m.appearance);
    s.meshes.push_back(m);
  }
  // Names identify parts in messages and in the GUI: they must be unique.
  std::vector<std::string> names;
  for (const auto& c : s.cabinets) {
    names.push_back(c.name);
    for (const auto& d : c.drawers) names.push_back(c.name + "/" + d.name);
    for (const auto& d : c.doors) names.push_back(c.name + "/" + d.name);
  }
  for (const auto& o : s.obstacles) names.push_back(o.name);
  for (const auto& b : s.boards) names.push_back(b.name);
  for (const auto& m : s.models) names.push_back(m.name);
  for (const auto& m : s.meshes) names.push_back(m.name);
  for (std::size_t i = 0; i < names.size(); ++i) {
    for (std::size_t j = i + 1; j < names.size(); ++j) {
      if (names[i] == names[j]) {
        ctx.fail("two parts are both called \"" + names[i] + "\"", "give every part its own name");
      }
    }
  }
  return s;
}

Scenario load_scenario(const std::filesystem::path& path,
                       std::optional<std::uint64_t> seed_override) {
  return scenario_from_json(read_json_file(path), path.string(), seed_override);
}

std::vector<std::string> builtin_scenario_names() {
  std::vector<std::string> out;
  for (const auto& t : detail::builtin_scenario_texts()) out.emplace_back(t.name);
  return out;
}

Scenario builtin_scenario(const std::string& name, std::optional<std::uint64_t> seed_override) {
  for (const auto& t : detail::builtin_scenario_texts()) {
    if (name == t.name) {
      const std::string source = "built-in scenario " + name;
      return scenario_from_json(parse_json_text(std::string(t.text), source), source,
                                seed_override);
    }
  }
  std::string list;
  for (const auto& n : builtin_scenario_names()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("--scenario", "", "no built-in scenario called \"" + name + "\"",
                   "use a file path or one of: " + list);
}

}  // namespace drawerbench::sim
