#include "core/sim/sim_camera.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/common/input_error.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/recording/demonstration.hpp"
#include "core/sim/render/urdf_model.hpp"

namespace drawerbench::sim {

SimCamera::SimCamera(CameraOptions options) : options_(std::move(options)) {}

void SimCamera::set_scene(const SimCell& cell, std::vector<render::TriangleMesh> extra) {
  std::vector<render::TriangleMesh> meshes;
  labels_.clear();
  std::uint32_t id = 1;
  for (const CellBox& b : cell.boxes()) {
    render::TriangleMesh m = render::box_mesh(b.pose, b.size);
    m.name = b.name;
    m.label = id;
    m.material.albedo = b.appearance.color.cast<float>();
    m.material.ir_reflectivity = static_cast<float>(b.appearance.ir_reflectivity);
    labels_.push_back({id, b.name, b.articulation});
    meshes.push_back(std::move(m));
    ++id;
  }
  // Calibration boards, in the base frame.
  const Eigen::Isometry3d T_B_W = cell.scenario().base_pose.inverse();
  for (const BoardSpec& b : cell.scenario().boards) {
    std::shared_ptr<const render::Texture> texture;
    try {
      texture = b.type == BoardSpec::Type::kCharuco
                    ? render::charuco_texture(b.squares_x, b.squares_y, b.square_m, b.marker_m,
                                              b.dictionary)
                    : render::chessboard_texture(b.squares_x, b.squares_y);
    } catch (const std::invalid_argument& e) {
      throw InputError(cell.scenario().source, "boards: " + b.name, e.what(),
                       "fix the board's type, squares, sizes or dictionary");
    }
    render::TriangleMesh m = render::textured_plane(T_B_W * b.pose, b.squares_x * b.square_m,
                                                    b.squares_y * b.square_m, texture);
    m.name = b.name;
    m.label = id;
    labels_.push_back({id, b.name, ""});
    meshes.push_back(std::move(m));
    ++id;
  }
  // OBJ meshes (visual only).
  for (const MeshSpec& spec : cell.scenario().meshes) {
    render::TriangleMesh m = render::load_obj(spec.obj);
    for (auto& v : m.vertices) v *= static_cast<float>(spec.scale);
    m.transform(T_B_W * spec.pose);
    m.name = spec.name;
    m.label = id;
    m.material.albedo = spec.appearance.color.cast<float>();
    m.material.ir_reflectivity = static_cast<float>(spec.appearance.ir_reflectivity);
    labels_.push_back({id, spec.name, ""});
    meshes.push_back(std::move(m));
    ++id;
  }
  // URDF models (visual only), one label per link.
  for (const ModelSpec& spec : cell.scenario().models) {
    auto& cached = urdf_cache_[{spec.urdf.string(), spec.scale}];
    if (!cached) {
      cached =
          std::make_shared<const render::UrdfModel>(render::UrdfModel::load(spec.urdf, spec.scale));
    }
    std::map<std::string, double> q(spec.joints.begin(), spec.joints.end());
    for (auto& m : cached->meshes(T_B_W * spec.pose, q, id, spec.name)) {
      labels_.push_back({m.label, m.name, ""});
      id = m.label + 1;
      meshes.push_back(std::move(m));
    }
  }
  std::vector<std::uint32_t> seen;
  for (auto& m : extra) {
    if (std::find(seen.begin(), seen.end(), m.label) == seen.end()) {
      seen.push_back(m.label);
      labels_.push_back({m.label, m.name, ""});
    }
    meshes.push_back(std::move(m));
  }
  raycaster_.set_meshes(std::move(meshes));
}

render::IdealFrame SimCamera::render_ideal(const Eigen::Isometry3d& T_B_C) const {
  return raycaster_.render(T_B_C, options_.intrinsics);
}

void SimCamera::render_ideal_into(const Eigen::Isometry3d& T_B_C, render::IdealFrame& out) const {
  raycaster_.render_into(T_B_C, options_.intrinsics, out);
}

std::optional<render::RgbdFrame> SimCamera::capture(const Eigen::Isometry3d& T_B_C,
                                                    std::mt19937_64& rng) const {
  return render::apply_sensor(render_ideal(T_B_C), options_.depth, options_.colour, rng);
}

std::vector<render::TriangleMesh> human_arm(const Eigen::Vector3d& shoulder,
                                            const Eigen::Vector3d& hand,
                                            const Eigen::Vector3d& up) {
  constexpr double kUpper = 0.30, kFore = 0.28;
  Eigen::Vector3d to_hand = hand - shoulder;
  double d = to_hand.norm();
  const Eigen::Vector3d dir = d > 1e-9 ? Eigen::Vector3d(to_hand / d) : Eigen::Vector3d::UnitX();
  d = std::min(d, kUpper + kFore - 1e-3);
  // Elbow in the plane of the reach and "down", by the law of cosines.
  const double a = (kUpper * kUpper - kFore * kFore + d * d) / (2.0 * d);
  const double hgt = std::sqrt(std::max(0.0, kUpper * kUpper - a * a));
  Eigen::Vector3d down = -up + up.dot(dir) * dir;
  down = down.norm() > 1e-6 ? Eigen::Vector3d(down.normalized()) : dir.unitOrthogonal();
  const Eigen::Vector3d elbow = shoulder + a * dir + hgt * down;
  const Eigen::Vector3d wrist = hand - 0.06 * (hand - elbow).normalized();
  std::vector<render::TriangleMesh> out;
  for (auto m :
       {render::capsule_mesh(shoulder, elbow, 0.045), render::capsule_mesh(elbow, wrist, 0.035)}) {
    out.push_back(std::move(m));
  }
  // The hand: a flat box around the grip point, along the forearm.
  const Eigen::Vector3d x = (hand - elbow).normalized();
  const Eigen::Vector3d y =
      x.cross(up).norm() > 1e-6 ? Eigen::Vector3d(x.cross(up).normalized()) : x.unitOrthogonal();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = x.cross(y);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = r;
  pose.translation() = hand;
  out.push_back(render::box_mesh(pose, Eigen::Vector3d(0.10, 0.085, 0.03)));
  for (auto& m : out) {
    m.label = kHumanLabel;
    m.name = "human arm";
    m.material.albedo = Eigen::Vector3f(0.85f, 0.65f, 0.55f);
    m.material.ir_reflectivity = 0.6f;
  }
  return out;
}

namespace {

using nlohmann::json;

double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

json matrix_json(const Eigen::Isometry3d& t) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r) {
    json row = json::array();
    for (int c = 0; c < 4; ++c) row.push_back(t.matrix()(r, c));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

namespace {

// The demonstration: rendered and written to *out, or (out == nullptr) only its ground truth.
std::string demonstration(const Scenario& scenario, const DemoOptions& o,
                          const std::filesystem::path* out) {
  if (o.frames < 2 || o.frames > 10000) {
    throw InputError("--frames", "", std::to_string(o.frames) + " frames", "use 2..10000");
  }
  if (!(o.fps > 0.0) || o.fps > 1000.0) {
    throw InputError("--fps", "", std::to_string(o.fps) + " fps", "use a rate in (0, 1000]");
  }
  SimCell cell(scenario);
  // The moving part: a drawer or door of the scenario, or a prismatic joint of a URDF model
  // ("model/joint"), whose moving link's outward bounding-box face is taken as the front.
  const ArticulationState* target = nullptr;
  auto arts = cell.articulations();
  const ModelSpec* model_spec = nullptr;
  std::string model_joint;
  double joint_lower = 0.0;
  HandleSpec model_handle;
  model_handle.standoff_m = 0.02;  // the hand grips the front's edge
  double model_width = 0.0, model_height = 0.0;
  for (const auto& m : scenario.models) {
    if (o.part.rfind(m.name + "/", 0) != 0) continue;
    const render::UrdfModel model = render::UrdfModel::load(m.urdf, m.scale);
    const std::string jn = o.part.substr(m.name.size() + 1);
    const render::UrdfModel::Joint* j = model.joint(jn);
    if (!j || j->type != render::UrdfModel::Joint::Type::kPrismatic) {
      throw InputError("--part", "",
                       "\"" + o.part + "\" is not a prismatic joint of model " + m.name,
                       "name a prismatic joint (a drawer) of the URDF");
    }
    const render::TriangleMesh* mesh = model.link_mesh(j->child);
    if (!mesh) {
      throw InputError(m.urdf.string(), "link " + j->child, "the drawer's link has no geometry",
                       "give the link a visual");
    }
    std::map<std::string, double> q0(m.joints.begin(), m.joints.end());
    joint_lower = std::min(j->lower, j->upper);
    q0[jn] = joint_lower;
    const Eigen::Isometry3d T_B_L =
        scenario.base_pose.inverse() * m.pose * model.link_poses(q0).at(j->child);
    Eigen::Vector3f lo = mesh->vertices.front(), hi = lo;
    for (const auto& v : mesh->vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    // The face the drawer opens towards (largest component of the axis, in the link frame).
    int ax = 0;
    j->axis.cwiseAbs().maxCoeff(&ax);
    const double sign = j->axis[ax] > 0 ? 1.0 : -1.0;
    Eigen::Vector3d centre = 0.5 * (lo + hi).cast<double>();
    centre[ax] = sign > 0 ? hi[ax] : lo[ax];
    const Eigen::Vector3d x_A = -(T_B_L.linear() * j->axis).normalized();  // into the cabinet
    // z_A: the in-plane box axis closest to up; y_A = z_A x x_A.
    int zi = -1;
    double best = -1.0;
    for (int k = 0; k < 3; ++k) {
      if (k == ax) continue;
      const double c = std::abs((T_B_L.linear().col(k)).z());
      if (c > best) {
        best = c;
        zi = k;
      }
    }
    Eigen::Vector3d z_A = T_B_L.linear().col(zi);
    if (z_A.z() < 0) z_A = -z_A;
    z_A = (z_A - z_A.dot(x_A) * x_A).normalized();
    const int yi = 3 - ax - zi;
    Eigen::Isometry3d A0 = Eigen::Isometry3d::Identity();
    A0.linear().col(0) = x_A;
    A0.linear().col(1) = z_A.cross(x_A);
    A0.linear().col(2) = z_A;
    A0.translation() = T_B_L * centre;
    model_width = hi[yi] - lo[yi];
    model_height = hi[zi] - lo[zi];
    ArticulationState a;
    a.name = o.part;
    a.position = 0.0;
    a.min = 0.0;
    a.max = std::abs(j->upper - j->lower);
    a.front_pose = A0;
    arts.push_back(a);
    model_spec = &m;
    model_joint = jn;
  }
  for (const auto& a : arts) {
    if ((o.part.empty() && !a.door && !target) || a.name == o.part) target = &a;
  }
  if (!target) {
    std::string names;
    for (const auto& a : arts) names += (names.empty() ? "" : ", ") + a.name;
    throw InputError(
        "--part", "", o.part.empty() ? "the scenario has no drawer" : "no part \"" + o.part + "\"",
        names.empty() ? "add a drawer or door to the scenario" : "use one of: " + names);
  }
  const std::string name = target->name;
  const bool door = target->door;
  const HandleSpec* handle = nullptr;
  double width = 0, height = 0, thickness = 0;
  bool left_hinge = true;
  for (const auto& c : scenario.cabinets) {
    for (const auto& d : c.drawers) {
      if (c.name + "/" + d.name == name) {
        handle = &d.handle;
        width = d.width_m;
        height = d.height_m;
      }
    }
    for (const auto& d : c.doors) {
      if (c.name + "/" + d.name == name) {
        handle = &d.handle;
        width = d.width_m;
        height = d.height_m;
        thickness = d.thickness_m;
        left_hinge = d.hinge == DoorSpec::Hinge::kLeft;
      }
    }
  }
  if (model_spec) {
    handle = &model_handle;
    width = model_width;
    height = model_height;
  }
  const double goal = std::clamp(o.opening, target->min, target->max);
  const double start = target->position;
  const kinematics::Joints q =
      o.q ? *o.q
          : (scenario.recording_q
                 ? *scenario.recording_q
                 : (scenario.initial_q
                        ? *scenario.initial_q
                        : kinematics::Joints{0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0}));
  const Eigen::Isometry3d T_B_F = kinematics::forward_kinematics(scenario.robot, q);
  const Eigen::Isometry3d T_B_C = T_B_F * scenario.tool.camera_mount;
  const geometry::UrPose tcp = geometry::to_ur_pose(T_B_F);

  recording::DemonstrationMeta meta;
  meta.source = "simulator";
  meta.scenario = scenario.name;
  const auto& k = o.camera.intrinsics;
  meta.intrinsics = {k.width, k.height, k.fx, k.fy, k.cx, k.cy};
  meta.depth_scale_m = o.camera.depth.depth_scale_m;
  std::optional<recording::DemonstrationWriter> writer;
  if (out) writer.emplace(*out, meta);

  SimCamera camera(o.camera);
  std::mt19937_64 rng(scenario.seed * 0x9E3779B97F4A7C15ULL + 17);
  const Eigen::Isometry3d A0 = target->front_pose;  // closed (initial) front
  const Eigen::Vector3d up = A0.linear().col(2);
  const Eigen::Vector3d handle_A(-handle->standoff_m, handle->offset_m.x(), handle->offset_m.y());
  // The demonstrator stands in front and to the side (away from the camera's line of sight).
  const Eigen::Vector3d shoulder = A0 * Eigen::Vector3d(-0.50, 0.30, 0.30 + handle_A.z());
  const Eigen::Vector3d rest = A0 * Eigen::Vector3d(-0.45, 0.45, handle_A.z() - 0.25);
  const double duration = o.frames / o.fps;
  std::vector<double> states;
  json frames_gt = json::array();
  for (int i = 0; i < o.frames; ++i) {
    const double t = i / o.fps;
    const double s = t / duration;
    // Phases: reach, pull (and push back), leave.
    double state = start;
    Eigen::Vector3d hand;
    const double reach_end = 0.2, pull_end = o.close_again ? 0.45 : 0.75, back_end = 0.75;
    if (s < reach_end) {
      state = start;
    } else if (s < pull_end) {
      state = start + (goal - start) * min_jerk((s - reach_end) / (pull_end - reach_end));
    } else if (o.close_again && s < back_end) {
      state = goal + (start - goal) * min_jerk((s - pull_end) / (back_end - pull_end));
    } else {
      state = o.close_again ? start : goal;
    }
    std::unique_ptr<SimCell> model_cell;  // a URDF part: the model's joint set in a copy
    if (model_spec) {
      Scenario moved = scenario;
      for (auto& m : moved.models) {
        if (m.name != model_spec->name) continue;
        std::erase_if(m.joints, [&](const auto& jq) { return jq.first == model_joint; });
        m.joints.emplace_back(model_joint, joint_lower + state);
      }
      model_cell = std::make_unique<SimCell>(moved);
    } else {
      cell.set_articulation_position(name, state);
    }
    Eigen::Isometry3d front = A0 * Eigen::Translation3d(-state, 0.0, 0.0);
    for (const auto& a : cell.articulations()) {
      if (a.name == name) front = a.front_pose;
    }
    const Eigen::Vector3d grip = front * handle_A;
    if (s < reach_end) {
      hand = rest + (grip - rest) * min_jerk(s / reach_end);
    } else if (s < 0.8) {
      hand = grip;  // on the handle while pulling (and pushing back)
    } else {
      const double leave = std::clamp((s - 0.8) / 0.2, 0.0, 1.0);
      hand = grip + (rest - grip) * min_jerk(leave);
    }
    std::vector<render::TriangleMesh> extra = human_arm(shoulder, hand, up);
    if (o.distractor) {
      const Eigen::Vector3d p = o.distractor->from + (o.distractor->to - o.distractor->from) * s;
      render::TriangleMesh box =
          render::box_mesh(Eigen::Isometry3d(Eigen::Translation3d(p)), o.distractor->size);
      box.name = "distractor";
      box.label = kDistractorLabel;
      box.material.albedo = Eigen::Vector3f(0.2f, 0.4f, 0.8f);
      extra.push_back(std::move(box));
    }
    extra.insert(extra.end(), o.clutter.begin(), o.clutter.end());
    if (!writer) {
      // Only the truth: the scene once (its labels), no frames.
      if (i == 0) camera.set_scene(model_cell ? *model_cell : cell, std::move(extra));
      states.push_back(state);
      frames_gt.push_back({{"index", i}, {door ? "state_rad" : "state_m", state}});
      continue;
    }
    camera.set_scene(model_cell ? *model_cell : cell, std::move(extra));
    const auto frame = camera.capture(T_B_C, rng);
    states.push_back(state);
    if (!frame) continue;  // a dropped frame: nothing recorded, like a real camera
    recording::Frame f;
    f.width = frame->width;
    f.height = frame->height;
    f.rgb = frame->rgb;
    f.depth = frame->depth;
    if (o.write_labels) {
      f.labels.resize(frame->label.size());
      for (std::size_t p = 0; p < frame->label.size(); ++p) {
        f.labels[p] = static_cast<std::uint16_t>(std::min<std::uint32_t>(frame->label[p], 65535U));
      }
    }
    writer->add(f, t, tcp.to_array(), q);
    frames_gt.push_back({{"index", static_cast<int>(writer->meta().frames.size()) - 1},
                         {door ? "state_rad" : "state_m", state}});
  }

  // Ground truth: the front at its initial state, in the camera frame.
  const Eigen::Isometry3d T_C_B = T_B_C.inverse();
  const Eigen::Isometry3d T_C_A = T_C_B * A0;
  json gt = {{"class", door ? "door" : "drawer"},
             {"part", name},
             {"T_C_A", matrix_json(T_C_A)},
             {"width_m", width},
             {"height_m", height},
             {"handle_C", {(T_C_A * handle_A).x(), (T_C_A * handle_A).y(), (T_C_A * handle_A).z()}},
             {"T_T_C", matrix_json(scenario.tool.camera_mount)},
             {"frames", frames_gt}};
  json labels = json::array();
  for (const auto& l : camera.labels()) {
    labels.push_back({{"id", l.id}, {"name", l.name}, {"articulation", l.articulation}});
  }
  gt["labels"] = labels;
  json st = json::array();
  for (const auto& f : frames_gt)
    st.push_back(f.contains("state_m") ? f["state_m"] : f["state_rad"]);
  gt[door ? "states_rad" : "states_m"] = st;
  if (door) {
    const double side = left_hinge ? 1.0 : -1.0;
    const Eigen::Vector3d hinge_A(thickness, side * width / 2.0, 0.0);
    gt["hinge_point_C"] = {(T_C_A * hinge_A).x(), (T_C_A * hinge_A).y(), (T_C_A * hinge_A).z()};
    const Eigen::Vector3d axis = T_C_A.linear().col(2);
    gt["hinge_axis_C"] = {axis.x(), axis.y(), axis.z()};
  }
  const std::string text = gt.dump(2) + "\n";
  if (writer) writer->write_json("ground_truth.json", text);
  return text;
}

}  // namespace

std::string write_demonstration(const Scenario& scenario, const DemoOptions& o,
                                const std::filesystem::path& out) {
  return demonstration(scenario, o, &out);
}

std::string demonstration_truth(const Scenario& scenario, const DemoOptions& o) {
  return demonstration(scenario, o, nullptr);
}

}  // namespace drawerbench::sim
