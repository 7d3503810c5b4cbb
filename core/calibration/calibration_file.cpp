#include "core/calibration/calibration_file.hpp"

#include <chrono>
#include <ctime>

#include "core/common/file_io.hpp"
#include "core/common/input_error.hpp"
#include "core/common/json_fields.hpp"
#include "core/common/text.hpp"
#include "core/geometry/pose_json.hpp"

namespace drawerbench::calibration {

namespace {
constexpr const char* kFormat = "drawerbench-calibration";

}  // namespace

std::string utc_now_iso8601() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

CalibrationFile::HandEye hand_eye_entry(const HandEyeResult& r) {
  CalibrationFile::HandEye h;
  h.T_T_C = r.T_T_C;
  h.method = r.method;
  h.initial_method = r.initial_method;
  h.reprojection_px = r.reprojection_px;
  for (const auto& s : r.samples) {
    if (s.corners > 0 && !s.outlier) ++h.samples;
    if (s.outlier) ++h.outliers;
  }
  h.sigma_translation_m = r.sigma_translation_m;
  h.sigma_rotation_deg = r.sigma_rotation_deg;
  h.max_rotation_deg = r.diversity.max_rotation_deg;
  nlohmann::json samples = nlohmann::json::array(), methods = nlohmann::json::array();
  for (const auto& s : r.samples) {
    samples.push_back({{"name", s.name},
                       {"corners", s.corners},
                       {"rms_px", s.rms_px},
                       {"max_px", s.max_px},
                       {"outlier", s.outlier}});
  }
  for (const auto& m : r.methods) {
    nlohmann::json j = {{"method", m.method}, {"ok", m.ok}};
    if (m.ok) {
      j["heldout_px"] = m.heldout_px;
      j["fit_px"] = m.fit_px;
      j["T_T_C"] = geometry::transform_to_json(m.T_T_C);
    } else {
      j["error"] = m.error;
    }
    methods.push_back(j);
  }
  h.report = {
      {"per_sample", samples},
      {"methods", methods},
      {"T_B_board", geometry::transform_to_json(r.T_B_board)},
      {"diversity",
       {{"max_rotation_deg", r.diversity.max_rotation_deg},
        {"axis_spread",
         {r.diversity.axis_spread(0), r.diversity.axis_spread(1), r.diversity.axis_spread(2)}},
        {"hint", r.diversity.hint}}}};
  return h;
}

nlohmann::json calibration_to_json(const CalibrationFile& f) {
  nlohmann::json j = {
      {"format", kFormat}, {"version", kCalibrationFormatVersion}, {"created_utc", f.created_utc}};
  if (!f.robot.empty()) j["robot"] = f.robot;
  if (f.camera) j["camera"] = intrinsics_to_json(*f.camera);
  if (f.board) j["board"] = board_to_json(*f.board);
  if (f.hand_eye) {
    const auto& h = *f.hand_eye;
    j["hand_eye"] = {{"T_T_C", geometry::transform_to_json(h.T_T_C)},
                     {"method", h.method},
                     {"initial_method", h.initial_method},
                     {"reprojection_px", h.reprojection_px},
                     {"samples", h.samples},
                     {"outliers", h.outliers},
                     {"sigma_translation_m", h.sigma_translation_m},
                     {"sigma_rotation_deg", h.sigma_rotation_deg},
                     {"max_rotation_deg", h.max_rotation_deg},
                     {"report", h.report.is_null() ? nlohmann::json::object() : h.report}};
  }
  if (f.tcp_to_gripper) {
    j["tcp_to_gripper"] = {{"T_T_G", geometry::transform_to_json(f.tcp_to_gripper->T_T_G)},
                           {"source", f.tcp_to_gripper->source}};
  }
  return j;
}

CalibrationFile calibration_from_json(const nlohmann::json& v, const std::string& source) {
  const JsonContext ctx(source);
  require_object(v, ctx);
  reject_unknown_members(v,
                         {"format", "version", "created_utc", "robot", "camera", "board",
                          "hand_eye", "tcp_to_gripper"},
                         ctx);
  const std::string format = read_string(require_member(v, "format", ctx), ctx.member("format"));
  if (format != kFormat) {
    ctx.member("format").fail("\"" + format + "\" is not a calibration file",
                              "give a file written by `drawerctl calibrate`");
  }
  const double version =
      read_finite_number(require_member(v, "version", ctx), ctx.member("version"));
  if (version != std::floor(version) || version < 1) {
    ctx.member("version").fail("value " + describe_json_value(v["version"]), "must be 1");
  }
  if (version > kCalibrationFormatVersion) {
    ctx.member("version").fail("version " + std::to_string(static_cast<int>(version)) +
                                   " was written by a newer DrawerBench",
                               "update DrawerBench, or calibrate again with this one");
  }
  CalibrationFile f;
  if (v.contains("created_utc"))
    f.created_utc = read_string(v["created_utc"], ctx.member("created_utc"));
  if (v.contains("robot")) f.robot = read_string(v["robot"], ctx.member("robot"));
  if (v.contains("camera")) f.camera = intrinsics_from_json(v["camera"], source, "camera");
  if (v.contains("board")) {
    try {
      f.board = board_from_json(v["board"], source);
    } catch (const InputError& e) {
      throw InputError(source, "board." + e.field(), e.problem(), e.fix());
    }
  }
  if (v.contains("hand_eye")) {
    const JsonContext h = ctx.member("hand_eye");
    const auto& hv = require_object(v["hand_eye"], h);
    reject_unknown_members(
        hv,
        {"T_T_C", "method", "initial_method", "reprojection_px", "samples", "outliers",
         "sigma_translation_m", "sigma_rotation_deg", "max_rotation_deg", "report"},
        h);
    CalibrationFile::HandEye e;
    e.T_T_C = geometry::transform_from_json(require_member(hv, "T_T_C", h), h.member("T_T_C"));
    const auto number = [&](const char* key, double fallback) {
      return hv.contains(key) ? read_finite_number(hv[key], h.member(key)) : fallback;
    };
    e.method = hv.contains("method") ? read_string(hv["method"], h.member("method")) : "";
    e.initial_method = hv.contains("initial_method")
                           ? read_string(hv["initial_method"], h.member("initial_method"))
                           : "";
    e.reprojection_px =
        read_finite_number(require_member(hv, "reprojection_px", h), h.member("reprojection_px"));
    const double samples =
        read_finite_number(require_member(hv, "samples", h), h.member("samples"));
    if (samples < 0 || samples != std::floor(samples)) {
      h.member("samples").fail("value " + describe_json_value(hv["samples"]), "a sample count");
    }
    e.samples = static_cast<std::size_t>(samples);
    e.outliers = static_cast<std::size_t>(std::max(0.0, number("outliers", 0.0)));
    e.sigma_translation_m = number("sigma_translation_m", 0.0);
    e.sigma_rotation_deg = number("sigma_rotation_deg", 0.0);
    e.max_rotation_deg = number("max_rotation_deg", 0.0);
    if (hv.contains("report")) e.report = hv["report"];
    f.hand_eye = e;
  }
  if (v.contains("tcp_to_gripper")) {
    const JsonContext t = ctx.member("tcp_to_gripper");
    const auto& tv = require_object(v["tcp_to_gripper"], t);
    reject_unknown_members(tv, {"T_T_G", "source"}, t);
    CalibrationFile::TcpToGripper g;
    g.T_T_G = geometry::transform_from_json(require_member(tv, "T_T_G", t), t.member("T_T_G"));
    if (tv.contains("source")) g.source = read_string(tv["source"], t.member("source"));
    f.tcp_to_gripper = g;
  }
  return f;
}

CalibrationFile read_calibration(const std::filesystem::path& path) {
  return calibration_from_json(read_json_file(path), path.string());
}

void write_calibration(CalibrationFile file, const std::filesystem::path& path) {
  file.created_utc = utc_now_iso8601();
  write_file_atomically(path, calibration_to_json(file).dump(2) + "\n");
}

std::vector<std::string> calibration_problems(const CalibrationFile* f,
                                              const QualityThresholds& q) {
  std::vector<std::string> p;
  if (f == nullptr) {
    p.push_back(
        "no calibration: run `drawerctl calibrate handeye` (and `calibrate tcp-gripper`) "
        "first, or give one with --calibration");
    return p;
  }
  if (!f->camera) p.push_back("the calibration has no camera intrinsics");
  if (!f->hand_eye) {
    p.push_back(
        "the calibration has no hand-eye result (T_T_C): run `drawerctl calibrate handeye`");
  } else {
    const auto& h = *f->hand_eye;
    if (h.reprojection_px > q.max_reprojection_px) {
      p.push_back("hand-eye reprojection error " + fixed(h.reprojection_px, 3) + " px is above " +
                  fixed(q.max_reprojection_px, 3) +
                  " px: calibrate again (check the board's size and "
                  "that the robot stood still)");
    }
    if (h.samples < q.min_samples) {
      p.push_back("hand-eye used " + std::to_string(h.samples) + " samples, at least " +
                  std::to_string(q.min_samples) + " are required: collect more");
    }
    if (h.sigma_translation_m > q.max_sigma_translation_m) {
      p.push_back("hand-eye translation uncertainty " + fixed(h.sigma_translation_m * 1000.0, 2) +
                  " mm is above " + fixed(q.max_sigma_translation_m * 1000.0, 2) +
                  " mm: add samples with larger rotations");
    }
    if (h.sigma_rotation_deg > q.max_sigma_rotation_deg) {
      p.push_back("hand-eye rotation uncertainty " + fixed(h.sigma_rotation_deg, 3) +
                  " deg is above " + fixed(q.max_sigma_rotation_deg, 3) +
                  " deg: add samples with larger rotations");
    }
  }
  if (q.need_tcp_to_gripper && !f->tcp_to_gripper) {
    p.push_back(
        "the calibration has no TCP-to-gripper transform (T_T_G): run `drawerctl calibrate "
        "tcp-gripper`");
  }
  return p;
}

}  // namespace drawerbench::calibration
