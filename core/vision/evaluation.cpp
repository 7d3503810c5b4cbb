#include "core/vision/evaluation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <numbers>
#include <utility>

#include "core/common/input_error.hpp"
#include "core/common/json_fields.hpp"

namespace drawerbench::vision {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Eigen::Matrix4d read_matrix4(const json& value, const JsonContext& ctx) {
  if (!value.is_array() || value.size() != 4) {
    ctx.fail("expected a 4x4 matrix (4 rows of 4 numbers, row-major), got " +
             describe_json_value(value));
  }
  Eigen::Matrix4d m;
  for (std::size_t r = 0; r < 4; ++r) {
    const auto row = read_finite_array(value[r], 4, ctx.element(r));
    for (std::size_t c = 0; c < 4; ++c) {
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = row[c];
    }
  }
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (orth > 1e-6 || R.determinant() < 0.0) {
    ctx.fail("the rotation part is not a rotation (orthonormality error " + std::to_string(orth) +
             ")");
  }
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    ctx.fail("the last row must be [0, 0, 0, 1]");
  }
  return m;
}

Eigen::Vector3d read_vector3(const json& value, const JsonContext& ctx) {
  const auto v = read_finite_array(value, 3, ctx);
  return {v[0], v[1], v[2]};
}

double read_positive(const json& doc, const char* key, const JsonContext& ctx) {
  const double v = read_finite_number(require_member(doc, key, ctx), ctx.member(key));
  if (!(v > 0.0)) ctx.member(key).fail("must be positive, got " + std::to_string(v));
  return v;
}

bool read_bool(const json& doc, const char* key, const JsonContext& ctx) {
  if (!doc.contains(key)) return false;
  if (!doc[key].is_boolean()) {
    ctx.member(key).fail("expected true or false, got " + describe_json_value(doc[key]));
  }
  return doc[key].get<bool>();
}

double finite_or_inf(double v) { return std::isfinite(v) ? v : kInf; }

// The errors of a sample without a model: no geometry to compare.
SampleErrors unanswered() {
  SampleErrors e;
  e.position_error_m = e.axis_error_deg = e.width_error_m = e.height_error_m = kNaN;
  e.size_error_m = e.handle_height_error_m = e.handle_depth_error_m = kNaN;
  return e;
}

}  // namespace

GroundTruth read_ground_truth(const fs::path& file) {
  const json doc = read_json_file(file);
  const JsonContext ctx(file.string());
  reject_unknown_members(doc,
                         {"class", "part", "T_C_A", "width_m", "height_m", "states_m", "states_rad",
                          "hinge_point_C", "hinge_axis_C", "handle_C", "T_T_C", "frames", "labels"},
                         ctx);
  GroundTruth gt;
  const std::string cls = read_string(require_member(doc, "class", ctx), ctx.member("class"));
  if (cls == "drawer") {
    gt.cls = ArticulationClass::kDrawer;
  } else if (cls == "door") {
    gt.cls = ArticulationClass::kDoor;
  } else {
    ctx.member("class").fail("unknown class \"" + cls + "\"", "use \"drawer\" or \"door\"");
  }
  if (doc.contains("part")) gt.part = read_string(doc["part"], ctx.member("part"));
  gt.T_C_A = read_matrix4(require_member(doc, "T_C_A", ctx), ctx.member("T_C_A"));
  gt.T_T_C = read_matrix4(require_member(doc, "T_T_C", ctx), ctx.member("T_T_C"));
  gt.width_m = read_positive(doc, "width_m", ctx);
  gt.height_m = read_positive(doc, "height_m", ctx);
  const char* states_key = gt.cls == ArticulationClass::kDrawer ? "states_m" : "states_rad";
  const char* other_key = gt.cls == ArticulationClass::kDrawer ? "states_rad" : "states_m";
  if (doc.contains(other_key)) {
    ctx.member(other_key).fail(std::string("does not belong to a ") + cls,
                               std::string("a ") + cls + " has " + states_key);
  }
  const json& states = require_member(doc, states_key, ctx);
  const JsonContext sctx = ctx.member(states_key);
  if (!states.is_array() || states.empty()) {
    sctx.fail("expected a non-empty array of numbers (one per recorded frame), got " +
              describe_json_value(states));
  }
  for (std::size_t i = 0; i < states.size(); ++i) {
    gt.states.push_back(read_finite_number(states[i], sctx.element(i)));
  }
  if (doc.contains("handle_C")) gt.handle_C = read_vector3(doc["handle_C"], ctx.member("handle_C"));
  if (doc.contains("hinge_point_C")) {
    gt.hinge_point_C = read_vector3(doc["hinge_point_C"], ctx.member("hinge_point_C"));
  }
  if (doc.contains("hinge_axis_C")) {
    gt.hinge_axis_C = read_vector3(doc["hinge_axis_C"], ctx.member("hinge_axis_C"));
  }
  return gt;
}

DatasetIndex read_dataset_index(const fs::path& dataset_dir) {
  const fs::path file = dataset_dir / "index.json";
  const json doc = read_json_file(file);
  const JsonContext ctx(file.string());
  reject_unknown_members(doc, {"format", "version", "preset", "seed", "samples"}, ctx);
  if (read_string(require_member(doc, "format", ctx), ctx.member("format")) !=
      "drawerbench-dataset") {
    ctx.member("format").fail("not a DrawerBench dataset index",
                              "expected \"drawerbench-dataset\" (drawerctl sim dataset)");
  }
  const json& ver = require_member(doc, "version", ctx);
  if (!ver.is_number_integer() || ver.get<std::int64_t>() != 1) {
    ctx.member("version").fail("unsupported version " + ver.dump(),
                               "this DrawerBench reads version 1");
  }
  DatasetIndex index;
  if (doc.contains("preset")) index.preset = read_string(doc["preset"], ctx.member("preset"));
  if (doc.contains("seed")) {
    if (!doc["seed"].is_number_unsigned() && !doc["seed"].is_number_integer()) {
      ctx.member("seed").fail("expected a whole number, got " + describe_json_value(doc["seed"]));
    }
    index.seed = doc["seed"].get<std::uint64_t>();
  }
  const json& samples = require_member(doc, "samples", ctx);
  if (!samples.is_array()) ctx.member("samples").fail("expected an array");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const JsonContext sctx = ctx.member("samples").element(i);
    const json& s = require_object(samples[i], sctx);
    reject_unknown_members(
        s,
        {"dir", "part", "class", "view", "distance_m", "azimuth_deg", "elevation_deg", "fronts",
         "dark_front", "low_light", "clutter", "distractor"},
        sctx);
    DatasetSampleInfo info;
    info.dir = read_string(require_member(s, "dir", sctx), sctx.member("dir"));
    const fs::path rel(info.dir);
    if (info.dir.empty() || rel.is_absolute() ||
        std::any_of(rel.begin(), rel.end(), [](const fs::path& p) { return p == ".."; })) {
      sctx.member("dir").fail("\"" + info.dir + "\" is not a directory inside the dataset",
                              "use the sample's directory name, e.g. \"000000\"");
    }
    if (s.contains("part")) info.part = read_string(s["part"], sctx.member("part"));
    info.cls = read_string(require_member(s, "class", sctx), sctx.member("class"));
    if (info.cls != "drawer" && info.cls != "door") {
      sctx.member("class").fail("unknown class \"" + info.cls + "\"", "use \"drawer\" or \"door\"");
    }
    info.view = read_string(require_member(s, "view", sctx), sctx.member("view"));
    if (info.view.empty() || !std::all_of(info.view.begin(), info.view.end(), [](char c) {
          return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
        })) {
      sctx.member("view").fail("\"" + info.view + "\" is not a view name",
                               "use front, left, right, above or below");
    }
    info.distance_m =
        read_finite_number(require_member(s, "distance_m", sctx), sctx.member("distance_m"));
    if (!(info.distance_m > 0.0)) sctx.member("distance_m").fail("must be positive");
    if (s.contains("azimuth_deg")) {
      info.azimuth_deg = read_finite_number(s["azimuth_deg"], sctx.member("azimuth_deg"));
    }
    if (s.contains("elevation_deg")) {
      info.elevation_deg = read_finite_number(s["elevation_deg"], sctx.member("elevation_deg"));
    }
    if (s.contains("fronts")) {
      const double f = read_finite_number(s["fronts"], sctx.member("fronts"));
      if (f < 1 || f > 1000 || f != std::floor(f)) {
        sctx.member("fronts").fail("expected a whole number of fronts in 1..1000");
      }
      info.fronts = static_cast<int>(f);
    }
    info.dark_front = read_bool(s, "dark_front", sctx);
    info.low_light = read_bool(s, "low_light", sctx);
    info.clutter = read_bool(s, "clutter", sctx);
    info.distractor = read_bool(s, "distractor", sctx);
    index.samples.push_back(std::move(info));
  }
  return index;
}

SampleErrors compare_detection(const DetectionResult& detection, const GroundTruth& truth,
                               const EvaluationThresholds& thresholds) {
  SampleErrors e;
  e.answered = detection.cls != ArticulationClass::kUnknown;
  e.class_correct = detection.cls == truth.cls;
  e.confidence = detection.confidence;
  if (!e.answered) {
    SampleErrors u = unanswered();
    u.class_correct = e.class_correct;
    u.confidence = e.confidence;
    return u;
  }
  const Eigen::Vector3d o_true = truth.T_C_A.block<3, 1>(0, 3);
  const Eigen::Vector3d x_true = truth.T_C_A.block<3, 1>(0, 0).normalized();
  const Eigen::Vector3d z_true = truth.T_C_A.block<3, 1>(0, 2).normalized();
  const Eigen::Vector3d o_det = detection.T_C_A.block<3, 1>(0, 3);
  const Eigen::Vector3d x_det = detection.T_C_A.block<3, 1>(0, 0).normalized();

  // Non-finite numbers in an answer make it infinitely wrong (and keep the sorting sane).
  e.position_error_m = finite_or_inf((o_det - o_true).norm());
  e.axis_error_deg = finite_or_inf(std::acos(std::clamp(x_det.dot(x_true), -1.0, 1.0)) * kRadToDeg);
  if (!x_det.allFinite()) e.axis_error_deg = kInf;
  e.width_error_m = finite_or_inf(std::abs(detection.width_m - truth.width_m));
  e.height_error_m = finite_or_inf(std::abs(detection.height_m - truth.height_m));
  e.size_error_m = std::max(e.width_error_m, e.height_error_m);

  const Eigen::Vector3d handle_true = truth.handle_C.value_or(o_true);
  e.handle_detected = detection.handle_C.has_value();
  if (detection.handle_C) {
    const Eigen::Vector3d d = *detection.handle_C - handle_true;
    e.handle_height_error_m = finite_or_inf(std::abs(d.dot(z_true)));
    e.handle_depth_error_m = finite_or_inf(std::abs(d.dot(x_true)));
  } else {
    e.handle_height_error_m = finite_or_inf(std::abs((o_det - handle_true).dot(z_true)));
    e.handle_depth_error_m = finite_or_inf(std::abs((o_det - o_true).dot(x_true)));
  }

  if (e.class_correct) {
    const std::vector<double>& states =
        truth.cls == ArticulationClass::kDrawer ? detection.states_m : detection.states_rad;
    const std::size_t n = std::min(states.size(), truth.states.size());
    std::vector<double> diffs;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(states[i])) continue;  // no estimate in this frame
      diffs.push_back(std::abs(states[i] - (truth.states[i] - truth.states.front())));
    }
    e.state_error = median_of(std::move(diffs));
    if (truth.cls == ArticulationClass::kDoor && truth.hinge_point_C) {
      const Eigen::Vector3d y_true = truth.T_C_A.block<3, 1>(0, 1).normalized();
      e.hinge_error_m = detection.hinge_point_C
                            ? finite_or_inf(std::abs(
                                  (*detection.hinge_point_C - *truth.hinge_point_C).dot(y_true)))
                            : kInf;
    }
  }

  e.success = e.class_correct && e.handle_height_error_m <= thresholds.handle_height_m &&
              e.handle_depth_error_m <= thresholds.handle_depth_m &&
              e.axis_error_deg <= thresholds.axis_deg && e.width_error_m <= thresholds.size_m &&
              e.height_error_m <= thresholds.size_m &&
              (!e.hinge_error_m || *e.hinge_error_m <= thresholds.hinge_m);
  e.confident_wrong = !e.success && detection.confidence >= thresholds.confident;
  return e;
}

std::vector<std::string> condition_groups(const DatasetSampleInfo& info, double true_width_m,
                                          double true_height_m) {
  std::vector<std::string> g;
  g.push_back("viewpoint_" + (info.view.empty() ? std::string("unknown") : info.view));
  g.push_back(info.distance_m < 0.8    ? "distance_near"
              : info.distance_m <= 1.2 ? "distance_mid"
                                       : "distance_far");
  if (true_width_m > 0.0 && true_height_m > 0.0) {
    const double area = true_width_m * true_height_m;
    g.push_back(area < 0.10 ? "size_small" : area < 0.20 ? "size_medium" : "size_large");
  }
  g.push_back(info.clutter || info.distractor ? "occlusion_occluded" : "occlusion_none");
  g.push_back(info.low_light || info.dark_front ? "lighting_low" : "lighting_normal");
  return g;
}

Eigen::Vector3d up_in_camera(const std::array<double, 6>& tcp_pose, const Eigen::Matrix4d& T_T_C) {
  const Eigen::Vector3d rv(tcp_pose[3], tcp_pose[4], tcp_pose[5]);
  const double angle = rv.norm();
  const Eigen::Matrix3d R_B_T = angle < 1e-12
                                    ? Eigen::Matrix3d::Identity()
                                    : Eigen::AngleAxisd(angle, rv / angle).toRotationMatrix();
  const Eigen::Matrix3d R_B_C = R_B_T * T_T_C.topLeftCorner<3, 3>();
  return R_B_C.transpose() * Eigen::Vector3d::UnitZ();
}

std::optional<double> median_of(std::vector<double> values) { return percentile_of(values, 50.0); }

std::optional<double> percentile_of(std::vector<double> values, double p) {
  std::erase_if(values, [](double v) { return std::isnan(v); });
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const auto hi = static_cast<std::size_t>(std::ceil(rank));
  if (lo == hi || values[lo] == values[hi]) return values[lo];
  return values[lo] + (values[hi] - values[lo]) * (rank - static_cast<double>(lo));
}

GroupMetrics aggregate(const std::vector<const SampleEvaluation*>& samples) {
  GroupMetrics m;
  m.count = static_cast<int>(samples.size());
  int successes = 0, correct = 0, confident_wrong = 0;
  std::vector<double> pos, axis, size, width, height, hh, hd, state_m, state_deg;
  for (const SampleEvaluation* s : samples) {
    if (!s->error.empty()) {
      ++m.errors;
      continue;
    }
    const SampleErrors& e = s->errors;
    successes += e.success ? 1 : 0;
    correct += e.class_correct ? 1 : 0;
    confident_wrong += e.confident_wrong ? 1 : 0;
    if (e.answered) {
      ++m.answered;
      pos.push_back(e.position_error_m);
      axis.push_back(e.axis_error_deg);
      size.push_back(e.size_error_m);
      width.push_back(e.width_error_m);
      height.push_back(e.height_error_m);
      hh.push_back(e.handle_height_error_m);
      hd.push_back(e.handle_depth_error_m);
    }
    if (e.state_error) {
      if (s->truth == ArticulationClass::kDoor) {
        state_deg.push_back(*e.state_error * kRadToDeg);
      } else {
        state_m.push_back(*e.state_error);
      }
    }
  }
  if (m.count > 0) {
    m.success_rate = static_cast<double>(successes) / m.count;
    m.class_accuracy = static_cast<double>(correct) / m.count;
    m.confident_wrong_rate = static_cast<double>(confident_wrong) / m.count;
  }
  m.median_position_error_m = median_of(pos);
  m.p95_position_error_m = percentile_of(pos, 95.0);
  m.median_axis_error_deg = median_of(axis);
  m.p95_axis_error_deg = percentile_of(axis, 95.0);
  m.median_size_error_m = median_of(size);
  m.median_width_error_m = median_of(width);
  m.median_height_error_m = median_of(height);
  m.median_handle_height_error_m = median_of(hh);
  m.median_handle_depth_error_m = median_of(hd);
  m.median_state_error_m = median_of(state_m);
  m.median_state_error_deg = median_of(state_deg);
  return m;
}

void summarise(DatasetEvaluation& evaluation) {
  std::vector<const SampleEvaluation*> all;
  std::map<std::string, std::vector<const SampleEvaluation*>> by_group;
  for (const auto& s : evaluation.samples) {
    all.push_back(&s);
    for (const auto& g : s.groups) by_group[g].push_back(&s);
  }
  evaluation.overall = aggregate(all);
  evaluation.groups.clear();
  for (const auto& [name, members] : by_group) evaluation.groups[name] = aggregate(members);
}

SampleEvaluation evaluate_sample(const fs::path& sample_dir, const DatasetSampleInfo& info,
                                 const GroundTruth& truth, const DetectorOptions& options,
                                 const EvaluationThresholds& thresholds) {
  SampleEvaluation out;
  out.info = info;
  out.truth = truth.cls;
  out.groups = condition_groups(info, truth.width_m, truth.height_m);
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const DepthSequence sequence = load_depth_sequence(sample_dir);
    out.load_s = seconds_since(t0);
    DetectorOptions opts = options;
    if (!opts.up_in_camera && !sequence.tcp_poses.empty()) {
      opts.up_in_camera = up_in_camera(sequence.tcp_poses.front(), truth.T_T_C);
    }
    const auto t1 = std::chrono::steady_clock::now();
    const DetectionResult detection = detect(sequence, opts);
    out.detect_s = seconds_since(t1);
    out.detected = detection.cls;
    out.reason = detection.reason;
    out.errors = compare_detection(detection, truth, thresholds);
  } catch (const InputError& e) {
    out.error = e.what();
  } catch (const std::exception& e) {
    out.error = std::string("detection failed: ") + e.what();
  }
  if (!out.error.empty()) out.errors = unanswered();
  return out;
}

DatasetEvaluation evaluate_dataset(const fs::path& dataset_dir, const DetectorOptions& options,
                                   const std::function<void(const SampleEvaluation&)>& on_sample,
                                   int limit, const EvaluationThresholds& thresholds) {
  const DatasetIndex index = read_dataset_index(dataset_dir);
  std::size_t n = index.samples.size();
  if (limit > 0) n = std::min(n, static_cast<std::size_t>(limit));
  std::vector<GroundTruth> truths;
  truths.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    truths.push_back(read_ground_truth(dataset_dir / index.samples[i].dir / "ground_truth.json"));
    if (truths.back().cls !=
        (index.samples[i].cls == "door" ? ArticulationClass::kDoor : ArticulationClass::kDrawer)) {
      throw InputError((dataset_dir / "index.json").string(),
                       "samples[" + std::to_string(i) + "].class",
                       "\"" + index.samples[i].cls + "\" disagrees with " +
                           (dataset_dir / index.samples[i].dir / "ground_truth.json").string(),
                       "regenerate the dataset (drawerctl sim dataset)");
    }
  }
  DatasetEvaluation ev;
  ev.dataset = dataset_dir;
  ev.thresholds = thresholds;
  for (std::size_t i = 0; i < n; ++i) {
    ev.samples.push_back(evaluate_sample(dataset_dir / index.samples[i].dir, index.samples[i],
                                         truths[i], options, thresholds));
    if (on_sample) on_sample(ev.samples.back());
  }
  summarise(ev);
  return ev;
}

namespace {

json optional_json(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? json(*v) : json(nullptr);
}
json number_json(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

json group_metrics_json(const GroupMetrics& m) {
  return {{"count", m.count},
          {"errors", m.errors},
          {"answered", m.answered},
          {"success_rate", m.success_rate},
          {"class_accuracy", m.class_accuracy},
          {"confident_wrong_rate", m.confident_wrong_rate},
          {"median_position_error_m", optional_json(m.median_position_error_m)},
          {"p95_position_error_m", optional_json(m.p95_position_error_m)},
          {"median_axis_error_deg", optional_json(m.median_axis_error_deg)},
          {"p95_axis_error_deg", optional_json(m.p95_axis_error_deg)},
          {"median_size_error_m", optional_json(m.median_size_error_m)},
          {"median_width_error_m", optional_json(m.median_width_error_m)},
          {"median_height_error_m", optional_json(m.median_height_error_m)},
          {"median_handle_height_error_m", optional_json(m.median_handle_height_error_m)},
          {"median_handle_depth_error_m", optional_json(m.median_handle_depth_error_m)},
          {"median_state_error_m", optional_json(m.median_state_error_m)},
          {"median_state_error_deg", optional_json(m.median_state_error_deg)}};
}

json evaluation_json(const DatasetEvaluation& ev) {
  json groups = json::object();
  for (const auto& [name, m] : ev.groups) groups[name] = group_metrics_json(m);
  json samples = json::array();
  for (const auto& s : ev.samples) {
    const SampleErrors& e = s.errors;
    samples.push_back({{"dir", s.info.dir},
                       {"class", to_string(s.truth)},
                       {"groups", s.groups},
                       {"error", s.error.empty() ? json(nullptr) : json(s.error)},
                       {"detected", to_string(s.detected)},
                       {"reason", s.reason},
                       {"confidence", number_json(e.confidence)},
                       {"success", e.success},
                       {"class_correct", e.class_correct},
                       {"confident_wrong", e.confident_wrong},
                       {"position_error_m", number_json(e.position_error_m)},
                       {"axis_error_deg", number_json(e.axis_error_deg)},
                       {"width_error_m", number_json(e.width_error_m)},
                       {"height_error_m", number_json(e.height_error_m)},
                       {"handle_height_error_m", number_json(e.handle_height_error_m)},
                       {"handle_depth_error_m", number_json(e.handle_depth_error_m)},
                       {"handle_detected", e.handle_detected},
                       {"state_error", optional_json(e.state_error)},
                       {"hinge_error_m", optional_json(e.hinge_error_m)},
                       {"load_s", s.load_s},
                       {"detect_s", s.detect_s}});
  }
  const auto& t = ev.thresholds;
  return {{"dataset", ev.dataset.string()},
          {"thresholds",
           {{"handle_height_m", t.handle_height_m},
            {"handle_depth_m", t.handle_depth_m},
            {"axis_deg", t.axis_deg},
            {"size_m", t.size_m},
            {"hinge_m", t.hinge_m},
            {"confident", t.confident}}},
          {"overall", group_metrics_json(ev.overall)},
          {"groups", groups},
          {"samples", samples}};
}

}  // namespace drawerbench::vision
