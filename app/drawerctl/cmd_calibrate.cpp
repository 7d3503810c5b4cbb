// drawerctl calibrate board | intrinsics | handeye | tcp-gripper, and bench handeye.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "app/drawerctl/cli_args.hpp"
#include "app/drawerctl/commands.hpp"
#include "app/session/sim_cell.hpp"
#include "core/calibration/board.hpp"
#include "core/calibration/calibration_file.hpp"
#include "core/calibration/collection.hpp"
#include "core/calibration/detection.hpp"
#include "core/calibration/hand_eye.hpp"
#include "core/calibration/intrinsics.hpp"
#include "core/common/file_io.hpp"
#include "core/common/input_error.hpp"
#include "core/common/json_fields.hpp"
#include "core/common/statistics.hpp"
#include "core/geometry/pose_json.hpp"
#include "core/geometry/rotation.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/planning/tcp_to_gripper.hpp"
#include "core/robot/primary_client.hpp"
#include "core/robot/rtde_client.hpp"
#include "core/sim/primary_server.hpp"
#include "core/sim/rtde_server.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/sim_camera.hpp"
#include "core/sim/sim_controller.hpp"
#include "core/workflow/workspace.hpp"

namespace drawerbench::cli {

namespace {

namespace fs = std::filesystem;
using calibration::BoardConfig;
using calibration::CameraIntrinsics;
using nlohmann::json;
using namespace std::chrono_literals;

constexpr double kDeg = 180.0 / M_PI;

// ---------------------------------------------------------------- shared options

struct BoardOptions {
  std::string file;  // board JSON; overrides the rest
  std::string type = "charuco";
  std::string squares = "8,6";
  double square_m = 0.035;
  double marker_m = 0.026;
  std::string dictionary = "DICT_5X5_100";
};

void add_board_options(CLI::App* c, BoardOptions& b) {
  c->add_option("--board", b.file, "board JSON file (docs/formats.md, \"Calibration board\")");
  c->add_option("--board-type", b.type, "charuco or chessboard")->capture_default_str();
  c->add_option("--squares", b.squares, "squares along x,y")->capture_default_str();
  c->add_option("--square", b.square_m, "square size, m")->capture_default_str();
  c->add_option("--marker", b.marker_m, "ChArUco marker size, m")->capture_default_str();
  c->add_option("--dictionary", b.dictionary, "ArUco dictionary")->capture_default_str();
}

BoardConfig board_config(const BoardOptions& o) {
  if (!o.file.empty()) return calibration::board_from_json(read_json_file(o.file), o.file);
  const auto sq = parse_numbers(o.squares, 2, "--squares", "8,6");
  json j = {{"type", o.type},
            {"squares", {sq[0], sq[1]}},
            {"square_m", o.square_m},
            {"marker_m", o.marker_m},
            {"dictionary", o.dictionary}};
  return calibration::board_from_json(j, "--squares/--square/--marker/--dictionary/--board-type");
}

json matrix_rows(const Eigen::Isometry3d& T) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r) {
    rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  }
  return rows;
}

std::string fixed(double v, int p) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(p) << v;
  return s.str();
}

// Saves into a workspace: calibration/<time>.json and a row in workbench.sqlite.
std::string save_to_workspace(const std::string& folder, const calibration::CalibrationFile& file) {
  workflow::Workspace ws(folder);
  fs::create_directories(fs::path(folder) / "calibration");
  const std::string name = ws.new_entry("calibration", "", ".json");
  calibration::write_calibration(file, fs::path(folder) / name);
  const auto stored = calibration::read_calibration(fs::path(folder) / name);
  const auto problems = calibration::calibration_problems(&stored, {});
  workflow::Workspace::CalibrationRow row;
  row.created_utc = stored.created_utc;
  row.file = name;
  if (stored.hand_eye) {
    row.method = stored.hand_eye->method;
    row.reprojection_px = stored.hand_eye->reprojection_px;
    row.samples = static_cast<std::int64_t>(stored.hand_eye->samples);
  }
  row.usable = problems.empty();
  for (const auto& p : problems) row.problems += p + "\n";
  ws.add_calibration(row);
  return name;
}

// ---------------------------------------------------------------- calibrate board

struct BoardFileOptions {
  BoardOptions board;
  std::string out;
  double dpi = 0.0;
  double margin_m = 0.01;
};

int board_file(const BoardFileOptions& o) {
  const BoardConfig b = board_config(o.board);
  const fs::path out(o.out);
  const std::string ext = out.extension().string();
  if (ext == ".pdf") {
    calibration::write_board_pdf(b, out, o.dpi > 0 ? o.dpi : 600.0, o.margin_m);
  } else if (ext == ".png") {
    calibration::write_board_png(b, out, o.dpi > 0 ? o.dpi : 300.0, o.margin_m);
  } else if (ext == ".json") {
    write_file_atomically(out, calibration::board_to_json(b).dump(2) + "\n");
  } else {
    throw InputError("--out", "", "\"" + o.out + "\" has no .pdf, .png or .json extension",
                     "name the file board.pdf (print at 100 %), board.png or board.json");
  }
  std::cout << "wrote " << o.out << ": " << b.squares_x << " x " << b.squares_y << " squares of "
            << b.square_m * 1000.0 << " mm (" << b.width_m() * 1000.0 << " x "
            << b.height_m() * 1000.0 << " mm board plus " << o.margin_m * 1000.0
            << " mm margin); print at 100 % and measure one square\n";
  return 0;
}

// ---------------------------------------------------------------- calibrate handeye

struct HandEyeCliOptions {
  bool sim = false;
  std::string scenario = "thesis_two_drawers";
  std::int64_t seed = 1;
  std::size_t samples = 15;
  double speedup = 10.0;
  std::string samples_dir;  // offline: poses.json + images
  std::string intrinsics;   // JSON file (intrinsics or a calibration file with "camera")
  BoardOptions board;
  std::string save_samples;  // write the collected samples (images + poses.json) here
  std::string out;
  std::string workspace;
  bool json = false;
  bool quiet = false;
};

struct HandEyeRun {
  calibration::HandEyeResult result;
  CameraIntrinsics intrinsics;
  BoardConfig board;
  std::vector<std::string> rejected;
  std::size_t collected = 0;
  std::optional<Eigen::Isometry3d> truth;  // simulator only
  double seconds = 0.0;
};

HandEyeRun run_sim_handeye(const HandEyeCliOptions& o, const BoardConfig& board) {
  HandEyeRun run;
  run.board = board;
  std::function<void(const std::string&)> progress;
  if (!o.quiet && !o.json) {
    progress = [](const std::string& s) { std::cerr << "calibrate: " << s << "\n"; };
  }
  session::SimHandEye he = session::simulated_hand_eye(
      o.scenario, static_cast<std::uint64_t>(o.seed), o.samples, o.speedup, board, progress);
  const calibration::AutoCalibrationResult& r = he.run;
  run.intrinsics = he.intrinsics;
  run.seconds = he.seconds;
  run.result = r.result;
  run.rejected = r.rejected;
  run.collected = r.samples.size();
  run.truth = he.truth;
  if (!o.save_samples.empty()) {
    // The images are not kept by the collector; the poses and detections are what re-solving
    // needs, so they are saved as a detections file.
    fs::create_directories(o.save_samples);
    json samples = json::array();
    for (const auto& s : r.samples) {
      json pts = json::array();
      for (std::size_t i = 0; i < s.detection.size(); ++i) {
        pts.push_back(
            {s.detection.ids[i], s.detection.image_points[i].x(), s.detection.image_points[i].y()});
      }
      samples.push_back({{"name", s.name},
                         {"tcp_pose", geometry::to_ur_pose(s.T_B_T).to_array()},
                         {"corners", pts}});
    }
    write_file_atomically(fs::path(o.save_samples) / "samples.json",
                          json{{"board", calibration::board_to_json(board)},
                               {"camera", calibration::intrinsics_to_json(run.intrinsics)},
                               {"samples", samples}}
                                  .dump(1) +
                              "\n");
  }
  return run;
}

// Offline: a folder with samples.json, either with detected corners (as --save-samples writes)
// or with an "image" per sample (PNG/JPEG, detected here).
HandEyeRun run_offline_handeye(const HandEyeCliOptions& o) {
  HandEyeRun run;
  const fs::path dir(o.samples_dir);
  const fs::path file = dir / "samples.json";
  const json doc = read_json_file(file);
  const JsonContext ctx(file.string());
  require_object(doc, ctx);
  run.board = doc.contains("board") ? calibration::board_from_json(doc["board"], file.string())
                                    : board_config(o.board);
  if (!o.intrinsics.empty()) {
    const json k = read_json_file(o.intrinsics);
    run.intrinsics = k.contains("camera")
                         ? calibration::intrinsics_from_json(k["camera"], o.intrinsics, "camera")
                         : calibration::intrinsics_from_json(k, o.intrinsics);
  } else if (doc.contains("camera")) {
    run.intrinsics = calibration::intrinsics_from_json(doc["camera"], file.string(), "camera");
  } else {
    throw InputError(file.string(), "camera", "no camera intrinsics",
                     "add \"camera\" to the file or give --intrinsics FILE");
  }
  const json& list = require_member(doc, "samples", ctx);
  if (!list.is_array()) ctx.member("samples").fail("not an array", "a list of samples");
  const auto corners3d = calibration::board_corners(run.board);
  std::vector<calibration::HandEyeSample> samples;
  std::size_t images = 0, poses = 0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const JsonContext e = ctx.member("samples").element(i);
    const json& s = require_object(list[i], e);
    calibration::HandEyeSample hs;
    hs.name = s.contains("name") ? read_string(s["name"], e.member("name"))
                                 : "sample " + std::to_string(i);
    if (s.contains("tcp_pose")) {
      hs.T_B_T =
          geometry::to_isometry(geometry::ur_pose_from_json(s["tcp_pose"], e.member("tcp_pose")));
      ++poses;
    }
    if (s.contains("image")) {
      ++images;
      const fs::path img = dir / read_string(s["image"], e.member("image"));
      const calibration::GreyImage g = calibration::read_grey_image(img.string());
      if (g.width != run.intrinsics.width || g.height != run.intrinsics.height) {
        throw InputError(img.string(), "",
                         "image is " + std::to_string(g.width) + " x " + std::to_string(g.height) +
                             ", the intrinsics are for " + std::to_string(run.intrinsics.width) +
                             " x " + std::to_string(run.intrinsics.height),
                         "use the intrinsics of the resolution the images were taken at");
      }
      hs.detection = calibration::detect_board(run.board, g, &run.intrinsics);
    } else if (s.contains("corners")) {
      ++images;
      const json& c = s["corners"];
      if (!c.is_array()) e.member("corners").fail("not an array", "[[id, u, v], ...]");
      for (std::size_t j = 0; j < c.size(); ++j) {
        const auto v = read_finite_array(c[j], 3, e.member("corners").element(j));
        const int id = static_cast<int>(v[0]);
        if (v[0] != id || id < 0 || static_cast<std::size_t>(id) >= corners3d.size()) {
          e.member("corners").element(j).fail(
              "corner id " + describe_json_value(c[j][0]) + " is not on the board",
              "ids run from 0 to " + std::to_string(corners3d.size() - 1));
        }
        hs.detection.ids.push_back(id);
        hs.detection.image_points.emplace_back(v[1], v[2]);
        hs.detection.object_points.push_back(corners3d[static_cast<std::size_t>(id)]);
      }
      if (hs.detection.size() < 6) hs.detection.problem = "fewer than 6 corners";
    }
    samples.push_back(hs);
  }
  if (images != poses || images != list.size()) {
    throw InputError(file.string(), "samples",
                     std::to_string(list.size()) + " samples with " + std::to_string(poses) +
                         " robot poses and " + std::to_string(images) + " images",
                     "every sample needs both a \"tcp_pose\" and an \"image\" (or \"corners\")");
  }
  run.collected = samples.size();
  const auto t0 = std::chrono::steady_clock::now();
  run.result = calibration::solve_hand_eye(samples, run.intrinsics);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

json handeye_json(const HandEyeRun& run) {
  const auto& r = run.result;
  json j = {{"T_T_C", matrix_rows(r.T_T_C)},
            {"method", r.method},
            {"initial_method", r.initial_method},
            {"reprojection_px", r.reprojection_px},
            {"samples", run.collected},
            {"corners", r.corners},
            {"rejected", run.rejected},
            {"sigma_translation_m", r.sigma_translation_m},
            {"sigma_rotation_deg", r.sigma_rotation_deg},
            {"diversity",
             {{"max_rotation_deg", r.diversity.max_rotation_deg}, {"hint", r.diversity.hint}}},
            {"seconds", run.seconds}};
  json methods = json::array();
  std::optional<std::pair<std::string, std::pair<double, double>>> best;
  for (const auto& m : r.methods) {
    json mj = {{"method", m.method}, {"ok", m.ok}};
    if (m.ok) {
      mj["heldout_px"] = m.heldout_px;
      mj["fit_px"] = m.fit_px;
      if (run.truth) {
        const double et = calibration::translation_difference_m(m.T_T_C, *run.truth);
        const double er = calibration::rotation_difference_deg(m.T_T_C, *run.truth);
        mj["error_translation_m"] = et;
        mj["error_rotation_deg"] = er;
        // "Best" = the smallest error against the truth (translation first, mm vs 0.1 deg).
        const double score = et / 0.001 + er / 0.1;
        if (!best || score < best->second.first / 0.001 + best->second.second / 0.1) {
          best = {m.method, {et, er}};
        }
      }
    } else {
      mj["error"] = m.error;
    }
    methods.push_back(mj);
  }
  j["methods"] = methods;
  json residuals = json::array();
  for (const auto& s : r.samples) {
    residuals.push_back({{"name", s.name},
                         {"corners", s.corners},
                         {"rms_px", s.rms_px},
                         {"max_px", s.max_px},
                         {"outlier", s.outlier}});
  }
  j["per_sample"] = residuals;
  if (run.truth) {
    j["error_translation_m"] = calibration::translation_difference_m(r.T_T_C, *run.truth);
    j["error_rotation_deg"] = calibration::rotation_difference_deg(r.T_T_C, *run.truth);
    j["true_T_T_C"] = matrix_rows(*run.truth);
    if (best) {
      j["opencv_best"] = {{"method", best->first},
                          {"error_translation_m", best->second.first},
                          {"error_rotation_deg", best->second.second}};
    }
  }
  return j;
}

void print_handeye(const HandEyeRun& run) {
  const auto& r = run.result;
  std::cout << "hand-eye from " << run.collected << " samples (" << r.corners
            << " corners): " << r.method
            << (r.method == "refined" ? " from " + r.initial_method : "") << ", reprojection "
            << fixed(r.reprojection_px, 3) << " px, sigma "
            << fixed(r.sigma_translation_m * 1000.0, 3) << " mm / "
            << fixed(r.sigma_rotation_deg, 4) << " deg\n";
  std::cout << "T_T_C =\n";
  for (int row = 0; row < 4; ++row) {
    std::cout << "  ";
    for (int c = 0; c < 4; ++c) std::cout << std::setw(11) << fixed(r.T_T_C(row, c), 6);
    std::cout << "\n";
  }
  std::cout << "methods (held-out reprojection):\n";
  for (const auto& m : r.methods) {
    std::cout << "  " << std::setw(10) << std::left << m.method << std::right;
    if (!m.ok) {
      std::cout << " failed: " << m.error << "\n";
      continue;
    }
    std::cout << " held-out " << fixed(m.heldout_px, 3) << " px, fit " << fixed(m.fit_px, 3)
              << " px";
    if (run.truth) {
      std::cout << ", error "
                << fixed(calibration::translation_difference_m(m.T_T_C, *run.truth) * 1000.0, 3)
                << " mm / " << fixed(calibration::rotation_difference_deg(m.T_T_C, *run.truth), 4)
                << " deg";
    }
    std::cout << "\n";
  }
  std::cout << "per sample (RMS / max px):\n";
  for (const auto& s : r.samples) {
    std::cout << "  " << s.name << ": " << s.corners << " corners, " << fixed(s.rms_px, 3) << " / "
              << fixed(s.max_px, 3) << (s.outlier ? "  OUTLIER (left out)" : "") << "\n";
  }
  for (const auto& rej : run.rejected) std::cout << "  rejected " << rej << "\n";
  if (!r.diversity.hint.empty()) std::cout << "pose diversity: " << r.diversity.hint << "\n";
  if (run.truth) {
    std::cout << "error against the simulator's truth: "
              << fixed(calibration::translation_difference_m(r.T_T_C, *run.truth) * 1000.0, 3)
              << " mm, " << fixed(calibration::rotation_difference_deg(r.T_T_C, *run.truth), 4)
              << " deg\n";
  }
}

int calibrate_handeye(const HandEyeCliOptions& o) {
  if (o.sim == !o.samples_dir.empty()) {
    throw InputError("--sim/--samples-dir", "", "give exactly one of --sim and --samples-dir",
                     "--sim drives the built-in simulated cell; --samples-dir DIR solves from "
                     "recorded samples (DIR/samples.json)");
  }
  if (o.samples < 5 || o.samples > 200) {
    throw InputError("--samples", "", "value " + std::to_string(o.samples),
                     "use 5..200 samples (15 recommended)");
  }
  if (!(o.speedup >= 1.0 && o.speedup <= 50.0)) {
    throw InputError("--speedup", "", "value " + std::to_string(o.speedup), "use 1..50");
  }
  const HandEyeRun run = o.sim ? run_sim_handeye(o, board_config(o.board)) : run_offline_handeye(o);
  calibration::CalibrationFile file;
  file.camera = run.intrinsics;
  file.board = run.board;
  file.hand_eye = calibration::hand_eye_entry(run.result);
  if (!o.out.empty()) {
    // Keep an existing file's TCP-to-gripper part.
    if (fs::exists(o.out)) {
      const auto old = calibration::read_calibration(o.out);
      file.tcp_to_gripper = old.tcp_to_gripper;
    }
    calibration::write_calibration(file, o.out);
  }
  std::string stored;
  if (!o.workspace.empty()) stored = save_to_workspace(o.workspace, file);
  if (o.json) {
    json j = handeye_json(run);
    if (!o.out.empty()) j["calibration_file"] = o.out;
    if (!stored.empty()) j["workspace_file"] = stored;
    print_json(j);
  } else {
    print_handeye(run);
    if (!o.out.empty()) std::cout << "wrote " << o.out << "\n";
    if (!stored.empty()) std::cout << "recorded in " << o.workspace << " as " << stored << "\n";
  }
  return 0;
}

// ---------------------------------------------------------------- bench handeye

struct BenchHandEyeOptions {
  std::int64_t seeds = 20;
  std::int64_t first_seed = 1;
  std::size_t samples = 15;
  double speedup = 10.0;
  bool json = false;
};

double median(std::vector<double> v) { return percentile(std::move(v), 0.5); }

int bench_handeye(const BenchHandEyeOptions& o) {
  std::vector<double> et, er, bt, br, secs, px;
  json per_seed = json::array();
  for (std::int64_t s = o.first_seed; s < o.first_seed + o.seeds; ++s) {
    HandEyeCliOptions h;
    h.sim = true;
    h.seed = s;
    h.samples = o.samples;
    h.speedup = o.speedup;
    h.quiet = true;
    const HandEyeRun run = run_sim_handeye(h, board_config(h.board));
    const json j = handeye_json(run);
    et.push_back(j["error_translation_m"]);
    er.push_back(j["error_rotation_deg"]);
    bt.push_back(j["opencv_best"]["error_translation_m"]);
    br.push_back(j["opencv_best"]["error_rotation_deg"]);
    px.push_back(run.result.reprojection_px);
    secs.push_back(run.seconds);
    per_seed.push_back({{"seed", s},
                        {"error_translation_m", j["error_translation_m"]},
                        {"error_rotation_deg", j["error_rotation_deg"]},
                        {"opencv_best", j["opencv_best"]},
                        {"reprojection_px", run.result.reprojection_px},
                        {"samples", run.collected},
                        {"seconds", run.seconds}});
    if (!o.json) {
      std::cerr << "seed " << s << ": " << fixed(et.back() * 1000.0, 3) << " mm, "
                << fixed(er.back(), 4) << " deg (best OpenCV "
                << j["opencv_best"]["method"].get<std::string>() << ": "
                << fixed(bt.back() * 1000.0, 3) << " mm, " << fixed(br.back(), 4) << " deg), "
                << fixed(run.seconds, 1) << " s\n";
    }
  }
  const json out = {{"seeds", o.seeds},
                    {"samples", o.samples},
                    {"median_error_translation_m", median(et)},
                    {"median_error_rotation_deg", median(er)},
                    {"max_error_translation_m", *std::max_element(et.begin(), et.end())},
                    {"max_error_rotation_deg", *std::max_element(er.begin(), er.end())},
                    {"opencv_best_median_error_translation_m", median(bt)},
                    {"opencv_best_median_error_rotation_deg", median(br)},
                    {"median_reprojection_px", median(px)},
                    {"median_seconds", median(secs)},
                    {"per_seed", per_seed}};
  if (o.json) {
    print_json(out);
  } else {
    std::cout << "hand-eye over " << o.seeds << " seeds, " << o.samples
              << " samples each: median error " << fixed(median(et) * 1000.0, 3) << " mm, "
              << fixed(median(er), 4) << " deg (worst "
              << fixed(out["max_error_translation_m"].get<double>() * 1000.0, 3) << " mm, "
              << fixed(out["max_error_rotation_deg"].get<double>(), 4)
              << " deg); best single OpenCV method: " << fixed(median(bt) * 1000.0, 3) << " mm, "
              << fixed(median(br), 4) << " deg; " << fixed(median(secs), 1)
              << " s per calibration\n";
  }
  return 0;
}

// ---------------------------------------------------------------- calibrate intrinsics

struct IntrinsicsCliOptions {
  bool sim = false;
  std::int64_t seed = 1;
  std::size_t views = 20;
  std::string images;   // folder of PNG/JPEG images
  std::string factory;  // JSON file with the camera's factory intrinsics
  BoardOptions board;
  std::string out;
  std::string workspace;
  bool json = false;
};

int calibrate_intrinsics_cmd(const IntrinsicsCliOptions& o) {
  const int given = (o.sim ? 1 : 0) + (o.images.empty() ? 0 : 1) + (o.factory.empty() ? 0 : 1);
  if (given != 1) {
    throw InputError("--sim/--images/--factory", "", "give exactly one of them",
                     "--images DIR calibrates from board images, --factory FILE takes the "
                     "camera's own intrinsics, --sim uses simulated images");
  }
  const BoardConfig board = board_config(o.board);
  calibration::IntrinsicsCalibration cal;
  std::vector<std::string> names;
  std::optional<CameraIntrinsics> truth;
  if (!o.factory.empty()) {
    const json k = read_json_file(o.factory);
    cal.intrinsics = calibration::intrinsics_from_json(k, o.factory);
    if (cal.intrinsics.source.empty()) cal.intrinsics.source = "factory";
  } else {
    std::vector<calibration::BoardDetection> views;
    int width = 0, height = 0;
    if (o.sim) {
      // A board held in front of the camera at varied distances and angles.
      sim::Scenario s = sim::empty_scenario();
      sim::BoardSpec spec;
      spec.name = "board";
      spec.squares_x = board.squares_x;
      spec.squares_y = board.squares_y;
      spec.square_m = board.square_m;
      spec.marker_m = board.marker_m;
      spec.dictionary = board.dictionary;
      spec.type = board.type == BoardConfig::Type::kCharuco ? sim::BoardSpec::Type::kCharuco
                                                            : sim::BoardSpec::Type::kChessboard;
      std::mt19937_64 rng(static_cast<std::uint64_t>(o.seed));
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      sim::CameraOptions co;
      co.depth.enabled = false;
      truth = session::intrinsics_from_render(co.intrinsics);
      width = co.intrinsics.width;
      height = co.intrinsics.height;
      for (std::size_t v = 0; v < o.views; ++v) {
        sim::Scenario sv = s;
        // The board's centre anywhere in the image (corners must reach the edges for the
        // distortion and the principal point), tilted up to about 35 degrees.
        const double d = 0.45 + 0.15 * u(rng);
        const double px = co.intrinsics.width * (0.5 + 0.32 * u(rng));
        const double py = co.intrinsics.height * (0.5 + 0.3 * u(rng));
        sim::BoardSpec b = spec;
        b.pose = Eigen::Translation3d((px - co.intrinsics.cx) / co.intrinsics.fx * d,
                                      (py - co.intrinsics.cy) / co.intrinsics.fy * d, d) *
                 Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                 Eigen::AngleAxisd(0.6 * u(rng), Eigen::Vector3d::UnitX()) *
                 Eigen::AngleAxisd(0.6 * u(rng), Eigen::Vector3d::UnitY()) *
                 Eigen::AngleAxisd(0.4 * u(rng), Eigen::Vector3d::UnitZ());
        sv.boards = {b};
        sim::SimCell cell(sv);
        sim::SimCamera camera(co);
        camera.set_scene(cell);
        const auto frame = camera.capture(Eigen::Isometry3d::Identity(), rng);
        if (!frame) continue;
        views.push_back(calibration::detect_board(
            board, calibration::grey_from_rgb(frame->rgb.data(), frame->width, frame->height)));
        names.push_back("view " + std::to_string(v));
      }
    } else {
      std::vector<fs::path> files;
      if (!fs::is_directory(o.images)) {
        throw InputError(o.images, "", "not a folder",
                         "give the folder that holds the board images");
      }
      for (const auto& e : fs::directory_iterator(o.images)) {
        const std::string ext = e.path().extension().string();
        if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") files.push_back(e.path());
      }
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        const calibration::GreyImage g = calibration::read_grey_image(f.string());
        if (width == 0) {
          width = g.width;
          height = g.height;
        } else if (g.width != width || g.height != height) {
          throw InputError(f.string(), "",
                           "image is " + std::to_string(g.width) + " x " +
                               std::to_string(g.height) + ", the first was " +
                               std::to_string(width) + " x " + std::to_string(height),
                           "use images of one resolution");
        }
        views.push_back(calibration::detect_board(board, g));
        names.push_back(f.filename().string());
      }
    }
    cal = calibration::calibrate_intrinsics(board, views, width, height);
  }
  calibration::CalibrationFile file;
  if (!o.out.empty() && fs::exists(o.out)) file = calibration::read_calibration(o.out);
  file.camera = cal.intrinsics;
  file.board = board;
  if (!o.out.empty()) calibration::write_calibration(file, o.out);
  const auto& k = cal.intrinsics;
  json j = {{"intrinsics", calibration::intrinsics_to_json(k)}, {"rms_px", cal.rms_px}};
  json views = json::array();
  for (std::size_t i = 0; i < cal.per_view_px.size(); ++i) {
    const bool outlier =
        std::find(cal.outliers.begin(), cal.outliers.end(), i) != cal.outliers.end();
    views.push_back({{"name", i < names.size() ? names[i] : std::to_string(i)},
                     {"rms_px", cal.per_view_px[i]},
                     {"outlier", outlier}});
  }
  j["views"] = views;
  j["warnings"] = cal.warnings;
  if (truth) {
    j["error_fx_px"] = k.fx - truth->fx;
    j["error_fy_px"] = k.fy - truth->fy;
    j["error_cx_px"] = k.cx - truth->cx;
    j["error_cy_px"] = k.cy - truth->cy;
  }
  if (o.json) {
    print_json(j);
  } else {
    std::cout << "intrinsics (" << k.source << "): " << k.width << " x " << k.height << ", fx "
              << fixed(k.fx, 2) << ", fy " << fixed(k.fy, 2) << ", cx " << fixed(k.cx, 2) << ", cy "
              << fixed(k.cy, 2) << ", distortion";
    for (double d : k.distortion) std::cout << " " << fixed(d, 5);
    std::cout << "\n";
    if (!cal.per_view_px.empty()) {
      std::cout << "RMS reprojection " << fixed(cal.rms_px, 3) << " px over " << cal.used.size()
                << " views\n";
      for (std::size_t i = 0; i < cal.per_view_px.size(); ++i) {
        std::cout << "  " << (i < names.size() ? names[i] : std::to_string(i)) << ": "
                  << (cal.per_view_px[i] < 0 ? std::string("board not found")
                                             : fixed(cal.per_view_px[i], 3) + " px")
                  << (std::find(cal.outliers.begin(), cal.outliers.end(), i) != cal.outliers.end()
                          ? "  OUTLIER (left out)"
                          : "")
                  << "\n";
      }
    }
    for (const auto& w : cal.warnings) std::cout << "warning: " << w << "\n";
    if (truth) {
      std::cout << "error against the simulator: fx " << fixed(k.fx - truth->fx, 3) << ", fy "
                << fixed(k.fy - truth->fy, 3) << ", cx " << fixed(k.cx - truth->cx, 3) << ", cy "
                << fixed(k.cy - truth->cy, 3) << " px\n";
    }
    if (!o.out.empty()) std::cout << "wrote " << o.out << "\n";
  }
  if (!o.workspace.empty()) save_to_workspace(o.workspace, file);
  return 0;
}

// ---------------------------------------------------------------- calibrate tcp-gripper

struct TcpGripperOptions {
  std::string host;  // read the TCP pose from this robot (RTDE)
  std::uint16_t rtde_port = 30004;
  std::string tcp_pose;     // x,y,z,rx,ry,rz as read on the pendant
  std::string tcp_rpy_deg;  // the pendant's RPY of the TCP
  std::string rpy_deg;      // entered directly: R_T_G as RPY
  std::string offset;       // entered directly: t_T_G
  double gripper_offset_m = 0.28;
  std::string out;
  bool json = false;
};

int calibrate_tcp_gripper(const TcpGripperOptions& o) {
  const int given = (o.host.empty() ? 0 : 1) + (o.tcp_pose.empty() ? 0 : 1) +
                    (o.tcp_rpy_deg.empty() ? 0 : 1) + (o.rpy_deg.empty() ? 0 : 1);
  if (given != 1) {
    throw InputError("--host/--tcp-pose/--tcp-rpy-deg/--rpy-deg", "", "give exactly one of them",
                     "--host H reads the TCP pose of the robot with the gripper placed in the "
                     "grasp orientation; --rpy-deg R,P,Y [--offset X,Y,Z] enters T_T_G directly");
  }
  if (!(o.gripper_offset_m >= 0.0 && o.gripper_offset_m <= 1.0)) {
    throw InputError(
        "--gripper-offset", "", "value " + std::to_string(o.gripper_offset_m),
        "the fingertip distance along z_T in metres (0..1), 0.28 for the thesis's tool");
  }
  Eigen::Isometry3d T_T_G;
  std::string source = "measured";
  std::optional<geometry::UrPose> measured;
  if (!o.host.empty()) {
    robot::RtdeClientOptions ro;
    ro.host = o.host;
    ro.port = o.rtde_port;
    robot::RtdeClient client(ro);
    client.connect();
    const auto recipe = client.setup_outputs({"actual_TCP_pose", "actual_qd"});
    client.start();
    const auto p = client.wait_next(2000ms);
    if (!p) throw std::runtime_error("no RTDE data from " + o.host + " within 2 s");
    measured =
        geometry::UrPose::from_array(p->get<std::array<double, 6>>(recipe, "actual_TCP_pose"));
    client.disconnect();
  } else if (!o.tcp_pose.empty()) {
    measured = geometry::UrPose::from_array(
        parse_array<6>(o.tcp_pose, "--tcp-pose", "0.1,-0.4,0.3,2.2,-2.2,0"));
  }
  if (measured) {
    T_T_G =
        planning::tcp_to_gripper_from_measurement(geometry::T_B_T(geometry::to_isometry(*measured)),
                                                  planning::thesis_R_B_G(), o.gripper_offset_m)
            .isometry();
  } else if (!o.tcp_rpy_deg.empty()) {
    const auto rpy = parse_array<3>(o.tcp_rpy_deg, "--tcp-rpy-deg", "90,45,0");
    T_T_G = planning::tcp_to_gripper_from_tcp_rpy(
                geometry::Rpy{rpy[0] / kDeg, rpy[1] / kDeg, rpy[2] / kDeg},
                planning::thesis_R_B_G(), o.gripper_offset_m)
                .isometry();
  } else {
    source = "entered";
    const auto rpy = parse_array<3>(o.rpy_deg, "--rpy-deg", "0,0,-135");
    const auto off = o.offset.empty() ? std::array<double, 3>{0, 0, o.gripper_offset_m}
                                      : parse_array<3>(o.offset, "--offset", "0,0,0.28");
    T_T_G =
        planning::tcp_to_gripper_direct(geometry::Rpy{rpy[0] / kDeg, rpy[1] / kDeg, rpy[2] / kDeg},
                                        Eigen::Vector3d(off[0], off[1], off[2]))
            .isometry();
  }
  calibration::CalibrationFile file;
  if (!o.out.empty() && fs::exists(o.out)) file = calibration::read_calibration(o.out);
  file.tcp_to_gripper = calibration::CalibrationFile::TcpToGripper{T_T_G, source};
  if (!o.out.empty()) calibration::write_calibration(file, o.out);
  const geometry::Rpy rpy = geometry::matrix_to_rpy(T_T_G.linear());
  if (o.json) {
    json j = {{"T_T_G", matrix_rows(T_T_G)},
              {"rpy_deg", {rpy.roll * kDeg, rpy.pitch * kDeg, rpy.yaw * kDeg}},
              {"offset_m", {T_T_G(0, 3), T_T_G(1, 3), T_T_G(2, 3)}},
              {"source", source}};
    if (measured) j["measured_tcp_pose"] = measured->to_array();
    if (!o.out.empty()) j["calibration_file"] = o.out;
    print_json(j);
  } else {
    std::cout << "T_T_G (" << source << ") =\n";
    for (int r = 0; r < 4; ++r) {
      std::cout << "  ";
      for (int c = 0; c < 4; ++c) std::cout << std::setw(11) << fixed(T_T_G(r, c), 6);
      std::cout << "\n";
    }
    std::cout << "RPY " << fixed(rpy.roll * kDeg, 3) << ", " << fixed(rpy.pitch * kDeg, 3) << ", "
              << fixed(rpy.yaw * kDeg, 3) << " deg; offset " << fixed(T_T_G(0, 3), 4) << ", "
              << fixed(T_T_G(1, 3), 4) << ", " << fixed(T_T_G(2, 3), 4) << " m\n";
    if (!o.out.empty()) std::cout << "wrote " << o.out << "\n";
  }
  return 0;
}

// ---------------------------------------------------------------- calibrate check

int calibrate_check(const std::string& path, bool json_out) {
  const calibration::CalibrationFile f = calibration::read_calibration(path);
  const auto problems = calibration::calibration_problems(&f, {});
  if (json_out) {
    print_json({{"file", path}, {"usable", problems.empty()}, {"problems", problems}});
  } else if (problems.empty()) {
    std::cout << path << ": usable for planning\n";
  } else {
    std::cout << path << ": NOT usable for planning:\n";
    for (const auto& p : problems) std::cout << "  - " << p << "\n";
  }
  return problems.empty() ? 0 : 2;
}

}  // namespace

void add_calibrate_commands(CLI::App& app, int& exit_code) {
  auto* cal =
      app.add_subcommand("calibrate", "calibration board, intrinsics, hand-eye, TCP-to-gripper");
  cal->require_subcommand(1);

  auto board_o = std::make_shared<BoardFileOptions>();
  auto* b = cal->add_subcommand("board",
                                "write a printable board (PDF or PNG at true scale) or its JSON");
  add_board_options(b, board_o->board);
  b->add_option("--out", board_o->out, "board.pdf, board.png or board.json")->required();
  b->add_option("--dpi", board_o->dpi, "resolution (PDF 600, PNG 300 by default)");
  b->add_option("--margin", board_o->margin_m, "white margin, m")->capture_default_str();
  b->callback([board_o, &exit_code] { exit_code = board_file(*board_o); });

  auto in = std::make_shared<IntrinsicsCliOptions>();
  auto* i =
      cal->add_subcommand("intrinsics", "camera intrinsics from board images (or the factory's)");
  i->add_flag("--sim", in->sim, "images of the simulated L515");
  i->add_option("--seed", in->seed, "simulator seed")->capture_default_str();
  i->add_option("--views", in->views, "simulated views")->capture_default_str();
  i->add_option("--images", in->images, "folder of board images (PNG/JPEG)");
  i->add_option("--factory", in->factory, "JSON with the camera's factory intrinsics");
  add_board_options(i, in->board);
  i->add_option("--out", in->out, "calibration file to write (or update)");
  i->add_option("--workspace", in->workspace, "record in this workspace too");
  i->add_flag("--json", in->json, "print JSON");
  i->callback([in, &exit_code] { exit_code = calibrate_intrinsics_cmd(*in); });

  auto he = std::make_shared<HandEyeCliOptions>();
  auto* h = cal->add_subcommand("handeye", "hand-eye calibration (camera on the tool), T_T_C");
  h->add_flag("--sim", he->sim, "drive the built-in simulated cell through automatic viewpoints");
  h->add_option("--scenario", he->scenario, "built-in scenario for --sim")->capture_default_str();
  h->add_option("--seed", he->seed, "simulator seed")->capture_default_str();
  h->add_option("--samples", he->samples, "samples to collect")->capture_default_str();
  h->add_option("--speedup", he->speedup, "simulated clock speed-up")->capture_default_str();
  h->add_option("--samples-dir", he->samples_dir, "solve from DIR/samples.json (recorded samples)");
  h->add_option("--intrinsics", he->intrinsics, "camera intrinsics (JSON, or a calibration file)");
  add_board_options(h, he->board);
  h->add_option("--save-samples", he->save_samples, "write the collected samples to this folder");
  h->add_option("--out", he->out, "calibration file to write (keeps its T_T_G)");
  h->add_option("--workspace", he->workspace, "record in this workspace too");
  h->add_flag("--json", he->json, "print JSON");
  h->callback([he, &exit_code] { exit_code = calibrate_handeye(*he); });

  auto tg = std::make_shared<TcpGripperOptions>();
  auto* t = cal->add_subcommand("tcp-gripper", "TCP-to-gripper transform T_T_G (thesis 5.3.2)");
  t->add_option("--host", tg->host, "read the TCP pose from this robot (gripper placed by hand)");
  t->add_option("--rtde-port", tg->rtde_port, "RTDE port")->capture_default_str();
  t->add_option("--tcp-pose", tg->tcp_pose, "the TCP pose x,y,z,rx,ry,rz read on the pendant");
  t->add_option("--tcp-rpy-deg", tg->tcp_rpy_deg, "the TCP's RPY read on the pendant, degrees");
  t->add_option("--rpy-deg", tg->rpy_deg, "enter R_T_G directly as RPY, degrees");
  t->add_option("--offset", tg->offset, "with --rpy-deg: t_T_G x,y,z in m (default 0,0,offset)");
  t->add_option("--gripper-offset", tg->gripper_offset_m, "fingertips along z_T, m")
      ->capture_default_str();
  t->add_option("--out", tg->out, "calibration file to write (or update)");
  t->add_flag("--json", tg->json, "print JSON");
  t->callback([tg, &exit_code] { exit_code = calibrate_tcp_gripper(*tg); });

  auto check_file = std::make_shared<std::string>();
  auto check_json = std::make_shared<bool>(false);
  auto* c = cal->add_subcommand("check", "is a calibration file good enough to plan with?");
  c->add_option("file", *check_file, "calibration file")->required();
  c->add_flag("--json", *check_json, "print JSON");
  c->callback([check_file, check_json, &exit_code] {
    exit_code = calibrate_check(*check_file, *check_json);
  });

  // bench handeye (the bench subcommand exists already).
  CLI::App* bench = app.get_subcommand("bench");
  auto bo = std::make_shared<BenchHandEyeOptions>();
  auto* bh = bench->add_subcommand("handeye",
                                   "hand-eye accuracy over simulated seeds vs OpenCV's methods");
  bh->add_option("--seeds", bo->seeds, "number of seeds")->capture_default_str();
  bh->add_option("--first-seed", bo->first_seed, "first seed")->capture_default_str();
  bh->add_option("--samples", bo->samples, "samples per calibration")->capture_default_str();
  bh->add_option("--speedup", bo->speedup, "simulated clock speed-up")->capture_default_str();
  bh->add_flag("--json", bo->json, "print JSON");
  bh->callback([bo, &exit_code] { exit_code = bench_handeye(*bo); });
}

}  // namespace drawerbench::cli
