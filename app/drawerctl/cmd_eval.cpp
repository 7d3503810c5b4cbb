// drawerctl eval detect (the detector against a simulated dataset's ground truth) and bench detect
// (the detector's time from disk to model against PCL's planar segmentation of every frame).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_args.hpp"
#include "commands.hpp"
#include "core/common/input_error.hpp"
#include "core/vision/baseline/pcl_baseline.hpp"
#include "core/vision/detector.hpp"
#include "core/vision/evaluation.hpp"

namespace drawerbench::cli {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- eval detect

struct EvalDetectOptions {
  std::string dataset;
  bool json = false;
  int limit = 0;
};

std::string fixed(const std::optional<double>& v, double scale, int decimals) {
  if (!v || !std::isfinite(*v)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << *v * scale;
  return s.str();
}

std::string percent(double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(0) << v * 100.0 << "%";
  return s.str();
}

// Groups in a reading order: by condition, then near..far and small..large.
int group_rank(const std::string& name) {
  static const std::vector<std::string> order = {
      "viewpoint_front",    "viewpoint_left",  "viewpoint_right", "viewpoint_above",
      "viewpoint_below",    "distance_near",   "distance_mid",    "distance_far",
      "size_small",         "size_medium",     "size_large",      "occlusion_none",
      "occlusion_occluded", "lighting_normal", "lighting_low"};
  const auto it = std::find(order.begin(), order.end(), name);
  if (it != order.end()) return static_cast<int>(it - order.begin());
  return name.rfind("viewpoint_", 0) == 0 ? 4 : static_cast<int>(order.size());
}

constexpr int kNameWidth = 20, kRateWidth = 9, kNumberWidth = 10;

void print_metrics_header() {
  std::cout << std::left << std::setw(kNameWidth) << "group" << std::right << std::setw(5) << "n";
  for (const char* h : {"success", "class", "c.wrong"}) std::cout << std::setw(kRateWidth) << h;
  for (const char* h :
       {"pos cm", "pos p95", "axis deg", "axis p95", "size cm", "state cm", "state deg"}) {
    std::cout << std::setw(kNumberWidth) << h;
  }
  std::cout << "\n";
}

void print_metrics_row(const std::string& name, const vision::GroupMetrics& m) {
  std::cout << std::left << std::setw(kNameWidth) << name << std::right << std::setw(5) << m.count;
  for (double r : {m.success_rate, m.class_accuracy, m.confident_wrong_rate}) {
    std::cout << std::setw(kRateWidth) << percent(r);
  }
  for (const std::string& v :
       {fixed(m.median_position_error_m, 100.0, 1), fixed(m.p95_position_error_m, 100.0, 1),
        fixed(m.median_axis_error_deg, 1.0, 1), fixed(m.p95_axis_error_deg, 1.0, 1),
        fixed(m.median_size_error_m, 100.0, 1), fixed(m.median_state_error_m, 100.0, 1),
        fixed(m.median_state_error_deg, 1.0, 1)}) {
    std::cout << std::setw(kNumberWidth) << v;
  }
  std::cout << "\n";
}

void print_sample_line(const vision::SampleEvaluation& s) {
  std::cout << s.info.dir << "  " << std::left << std::setw(7) << vision::to_string(s.truth)
            << std::right;
  if (!s.error.empty()) {
    std::cout << "ERROR " << s.error << "\n";
    return;
  }
  const auto& e = s.errors;
  std::cout << "-> " << std::left << std::setw(8) << vision::to_string(s.detected) << std::right
            << " conf " << std::fixed << std::setprecision(2) << e.confidence;
  if (e.answered) {
    std::cout << "  pos " << fixed(e.position_error_m, 100.0, 1) << " cm  axis "
              << fixed(e.axis_error_deg, 1.0, 1) << " deg  size " << fixed(e.size_error_m, 100.0, 1)
              << " cm";
  }
  std::cout << "  " << (e.success ? "success" : (e.confident_wrong ? "CONFIDENT-WRONG" : "fail"));
  if (!e.answered && !s.reason.empty()) std::cout << " (" << s.reason << ")";
  std::cout << std::defaultfloat << "\n";
}

int eval_detect(const EvalDetectOptions& o) {
  if (o.limit < 0) throw InputError("--limit", "", std::to_string(o.limit), "use 0 (all) or more");
  const vision::DetectorOptions options;
  const vision::DatasetEvaluation ev = vision::evaluate_dataset(
      o.dataset, options,
      [&](const vision::SampleEvaluation& s) {
        if (!o.json) print_sample_line(s);
      },
      o.limit);
  if (o.json) {
    print_json(vision::evaluation_json(ev));
    return 0;
  }
  const auto& t = ev.thresholds;
  std::cout << "\nsuccess: class right, handle height and depth within " << t.handle_height_m * 100
            << " cm, axis within " << t.axis_deg << " deg, width and height within "
            << t.size_m * 100 << " cm, a door's hinge within " << t.hinge_m * 100
            << " cm across the front; confident wrong: not a success, not unknown, confidence >= "
            << t.confident << "\n";
  print_metrics_header();
  print_metrics_row("overall", ev.overall);
  std::vector<std::string> names;
  for (const auto& [name, m] : ev.groups) names.push_back(name);
  std::stable_sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
    return group_rank(a) < group_rank(b);
  });
  for (const auto& name : names) print_metrics_row(name, ev.groups.at(name));
  if (ev.overall.errors > 0) {
    std::cout << ev.overall.errors << " sample(s) could not be evaluated (ERROR lines above)\n";
  }
  return 0;
}

// ---------------------------------------------------------------- bench detect

struct BenchDetectOptions {
  std::string demo;
  int repeat = 3;
  bool json = false;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) { return vision::median_of(std::move(v)).value_or(0.0); }

int bench_detect(const BenchDetectOptions& o) {
  if (o.repeat < 1 || o.repeat > 1000) {
    throw InputError("--repeat", "", std::to_string(o.repeat), "use 1..1000");
  }
  // The up vector a calibrated robot would know: from the true camera mount when the
  // demonstration comes from the simulator (ground_truth.json), else the image's up.
  std::optional<Eigen::Matrix4d> T_T_C;
  if (fs::exists(fs::path(o.demo) / "ground_truth.json")) {
    T_T_C = vision::read_ground_truth(fs::path(o.demo) / "ground_truth.json").T_T_C;
  }
  std::vector<double> detect_s, baseline_s, load_s, segment_s;
  vision::DetectionResult model;
  vision::baseline::PlaneSegmentationResult planes;
  int frames = 0;
  for (int r = 0; r < o.repeat; ++r) {
    {
      const auto t0 = std::chrono::steady_clock::now();
      const vision::DepthSequence seq = vision::load_depth_sequence(o.demo);
      load_s.push_back(seconds_since(t0));
      vision::DetectorOptions options;
      if (T_T_C) options.up_in_camera = vision::up_in_camera(seq.tcp_poses.front(), *T_T_C);
      model = vision::detect(seq, options);
      detect_s.push_back(seconds_since(t0));
      frames = static_cast<int>(seq.depth_m.size());
    }
    {
      const auto t0 = std::chrono::steady_clock::now();
      const vision::DepthSequence seq = vision::load_depth_sequence(o.demo);
      planes = vision::baseline::segment_all_frames_pcl(seq);
      baseline_s.push_back(seconds_since(t0));
      segment_s.push_back(planes.seconds);
    }
  }
  const double d = median(detect_s), b = median(baseline_s);
  const double ratio = d > 0.0 ? b / d : 0.0;
  std::vector<double> per_frame(planes.planes_per_frame.begin(), planes.planes_per_frame.end());
  if (o.json) {
    print_json({{"demo", o.demo},
                {"frames", frames},
                {"repeat", o.repeat},
                {"detect_s", d},
                {"baseline_s", b},
                {"ratio", ratio},
                {"load_s", median(load_s)},
                {"baseline_segmentation_s", median(segment_s)},
                {"detected", vision::to_string(model.cls)},
                {"confidence", model.confidence},
                {"baseline_planes_per_frame_median", median(per_frame)}});
    return 0;
  }
  std::cout << std::fixed << std::setprecision(3) << "demonstration " << o.demo << ": " << frames
            << " frames, median of " << o.repeat << " run(s), each from disk\n"
            << "  detector (load_depth_sequence + detect):    " << d << " s -> "
            << vision::to_string(model.cls) << " (confidence " << std::setprecision(2)
            << model.confidence << ")\n"
            << std::setprecision(3) << "  baseline (load + PCL planes in every frame): " << b
            << " s (segmentation " << median(segment_s) << " s, median " << std::setprecision(0)
            << median(per_frame) << " planes per frame)\n"
            << std::setprecision(2) << "  ratio baseline / detector: " << ratio << "\n"
            << std::defaultfloat;
  return 0;
}

}  // namespace

void add_eval_commands(CLI::App& app, int& exit_code) {
  auto* eval = app.add_subcommand("eval", "evaluate DrawerBench's parts against ground truth");
  eval->require_subcommand(1);
  auto eo = std::make_shared<EvalDetectOptions>();
  auto* ed = eval->add_subcommand(
      "detect",
      "run the detector on every sample of a simulated dataset (drawerctl sim dataset) and "
      "compare with ground_truth.json, overall and per condition group");
  ed->add_option("--dataset", eo->dataset, "dataset directory (with index.json)")->required();
  ed->add_option("--limit", eo->limit, "evaluate only the first N samples (0 = all)")
      ->capture_default_str();
  ed->add_flag("--json", eo->json, "print JSON (overall, groups.<name>, samples)");
  ed->callback([eo, &exit_code] { exit_code = eval_detect(*eo); });

  CLI::App* bench = app.get_subcommand("bench");
  auto bo = std::make_shared<BenchDetectOptions>();
  auto* bd = bench->add_subcommand(
      "detect",
      "time the detector from disk to model against a baseline that segments every frame with "
      "PCL (IntegralImageNormalEstimation + OrganizedMultiPlaneSegmentation)");
  bd->add_option("demo", bo->demo, "demonstration directory")->required();
  bd->add_option("--repeat", bo->repeat, "runs of each (the median is reported)")
      ->capture_default_str();
  bd->add_flag("--json", bo->json, "print JSON (detect_s, baseline_s, ratio = baseline/detect)");
  bd->callback([bo, &exit_code] { exit_code = bench_detect(*bo); });
}

}  // namespace drawerbench::cli
