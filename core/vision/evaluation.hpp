#pragma once

// Detection evaluation against the simulator's ground truth (docs/formats.md, "Detection
// evaluation"): per-sample errors, success and confident-wrong answers, and their aggregation
// overall and per condition group of a dataset (`drawerctl eval detect`).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/vision/detector.hpp"

namespace drawerbench::vision {

// ground_truth.json of a simulated demonstration.
struct GroundTruth {
  ArticulationClass cls = ArticulationClass::kUnknown;  // kDrawer or kDoor
  std::string part;
  Eigen::Matrix4d T_C_A = Eigen::Matrix4d::Identity();  // S_A at the first state, camera frame
  double width_m = 0.0, height_m = 0.0;
  // Drawers: opening in metres; doors: angle in rad; one per recorded frame (absolute, so the
  // first frame's state need not be 0).
  std::vector<double> states;
  std::optional<Eigen::Vector3d> handle_C;
  Eigen::Matrix4d T_T_C = Eigen::Matrix4d::Identity();  // flange to camera
  std::optional<Eigen::Vector3d> hinge_point_C, hinge_axis_C;
};

// Reads and checks ground_truth.json; InputError names the file and the field.
GroundTruth read_ground_truth(const std::filesystem::path& file);

// One entry of a dataset's index.json.
struct DatasetSampleInfo {
  std::string dir;  // relative to the dataset directory
  std::string part;
  std::string cls;   // "drawer" or "door"
  std::string view;  // front, left, right, above, below
  double distance_m = 0.0;
  double azimuth_deg = 0.0, elevation_deg = 0.0;
  int fronts = 1;
  bool dark_front = false, low_light = false, clutter = false, distractor = false;
};

struct DatasetIndex {
  std::string preset;
  std::uint64_t seed = 0;
  std::vector<DatasetSampleInfo> samples;
};

// Reads DIR/index.json; InputError names the file and the field.
DatasetIndex read_dataset_index(const std::filesystem::path& dataset_dir);

// The thresholds of a successful detection (the issue's) and of a confident answer.
struct EvaluationThresholds {
  double handle_height_m = 0.01;  // along z_A
  double handle_depth_m = 0.01;   // along x_A
  double axis_deg = 3.0;
  double size_m = 0.02;  // width and height each
  // Doors: the hinge's place across the front (along the true y_A); a hinge on the wrong side
  // opens the door the wrong way.
  double hinge_m = 0.03;
  // A non-unknown answer that is not a success is "confident wrong" when its confidence is at
  // least this: the detector claimed a model that would send the robot to the wrong place.
  double confident = 0.5;
};

// The errors of one detection against its ground truth. Geometric errors are computed for any
// non-unknown answer (also of the wrong class: both describe a front with S_A); for "unknown"
// they are NaN.
struct SampleErrors {
  bool answered = false;       // cls != unknown
  bool class_correct = false;  // cls == the true class
  double confidence = 0.0;
  double position_error_m = 0.0;  // |o_A(detected) - o_A(true)|, the front centres
  double axis_error_deg = 0.0;    // angle between the x_A axes (0..180)
  double width_error_m = 0.0, height_error_m = 0.0;  // absolute
  double size_error_m = 0.0;                         // max of the two
  // The grasp point's error along the true z_A (height) and x_A (depth). Height: the detected
  // handle_C, or the detected front centre when the detector reports no handle (the robot would
  // grasp there), against the true handle centre. Depth: the detected handle against the true
  // handle when a handle was detected, else the detected front face against the true front face
  // (the handle's standoff in front of the face is a planning parameter, not a detection).
  double handle_height_error_m = 0.0, handle_depth_error_m = 0.0;
  bool handle_detected = false;
  // Median over frames of |state - true state|, both relative to the first frame; metres for a
  // drawer, rad for a door; only when the class is right and both have states.
  std::optional<double> state_error;
  // Doors answered as doors: |(hinge point detected - true) . y_A(true)|, the hinge's place
  // across the front (its depth is left out: the detector's hinge lies in the front's plane,
  // the true one behind it by the door's thickness). A door without a hinge is infinitely off.
  std::optional<double> hinge_error_m;
  bool success = false;
  bool confident_wrong = false;
};

SampleErrors compare_detection(const DetectionResult& detection, const GroundTruth& truth,
                               const EvaluationThresholds& thresholds = {});

// The condition groups of a sample, as names used in `groups.<name>` (docs/formats.md):
// viewpoint_<view>; distance_near (< 0.8 m), distance_mid (0.8..1.2 m), distance_far (> 1.2 m);
// size_small (true front area < 0.10 m²), size_medium (0.10..0.20 m²), size_large (≥ 0.20 m²);
// occlusion_occluded (clutter or a distractor) or occlusion_none; lighting_low (low light or a
// dark front) or lighting_normal. The size group needs the true front (from the ground truth).
std::vector<std::string> condition_groups(const DatasetSampleInfo& info, double true_width_m,
                                          double true_height_m);

// Base +z in the camera frame from a capture pose (UR pose of the flange in the base frame) and
// the camera mount ^T T_C: R_C_B e_z = (R_B_T R_T_C)^T e_z.
Eigen::Vector3d up_in_camera(const std::array<double, 6>& tcp_pose, const Eigen::Matrix4d& T_T_C);

// The evaluation of one sample of a dataset.
struct SampleEvaluation {
  DatasetSampleInfo info;
  ArticulationClass truth = ArticulationClass::kUnknown;
  std::vector<std::string> groups;
  // Empty when it ran; otherwise why the sample could not be evaluated (its demonstration did
  // not load, or detect() threw). Such a sample counts as a failure, never as confident-wrong.
  std::string error;
  ArticulationClass detected = ArticulationClass::kUnknown;
  std::string reason;
  SampleErrors errors;
  double load_s = 0.0, detect_s = 0.0;
};

// Median, 95th percentile (linear interpolation between order statistics) and count of a set of
// values; nullopt for an empty set.
std::optional<double> median_of(std::vector<double> values);
std::optional<double> percentile_of(std::vector<double> values, double p);

struct GroupMetrics {
  int count = 0;     // samples in the group (errors included)
  int errors = 0;    // samples that could not be evaluated
  int answered = 0;  // non-unknown answers
  double success_rate = 0.0, class_accuracy = 0.0, confident_wrong_rate = 0.0;  // of count
  // Over the answered samples (nullopt when there are none).
  std::optional<double> median_position_error_m, p95_position_error_m;
  std::optional<double> median_axis_error_deg, p95_axis_error_deg;
  std::optional<double> median_size_error_m;
  std::optional<double> median_width_error_m, median_height_error_m;
  std::optional<double> median_handle_height_error_m, median_handle_depth_error_m;
  // Over the samples with a state error: drawers (metres), doors (degrees).
  std::optional<double> median_state_error_m, median_state_error_deg;
};

GroupMetrics aggregate(const std::vector<const SampleEvaluation*>& samples);

struct DatasetEvaluation {
  std::filesystem::path dataset;
  EvaluationThresholds thresholds;
  std::vector<SampleEvaluation> samples;
  GroupMetrics overall;
  std::map<std::string, GroupMetrics> groups;
};

// Fills `overall` and `groups` from `samples`.
void summarise(DatasetEvaluation& evaluation);

// Evaluates one demonstration against its ground truth: load_depth_sequence, the up vector
// (unless options has one) from the first frame's capture pose and the true camera mount, as a
// calibrated robot would know it, detect, compare. Never throws for the demonstration's own data:
// a load failure (or an exception out of detect) is recorded in `error`.
SampleEvaluation evaluate_sample(const std::filesystem::path& sample_dir,
                                 const DatasetSampleInfo& info, const GroundTruth& truth,
                                 const DetectorOptions& options,
                                 const EvaluationThresholds& thresholds = {});

// Evaluates the samples of DIR/index.json (the first `limit` when limit > 0), calling `on_sample`
// after each (progress), and summarises. Every ground truth is read before any detection runs:
// a missing or malformed index.json or ground_truth.json is an InputError naming the file (the
// dataset is broken; nothing can be scored), a demonstration that fails to load is a failed
// sample with its message.
DatasetEvaluation evaluate_dataset(
    const std::filesystem::path& dataset_dir, const DetectorOptions& options,
    const std::function<void(const SampleEvaluation&)>& on_sample = {}, int limit = 0,
    const EvaluationThresholds& thresholds = {});

// The `eval detect --json` document: {"dataset", "thresholds", "overall", "groups", "samples"};
// missing medians are null.
nlohmann::json group_metrics_json(const GroupMetrics& metrics);
nlohmann::json evaluation_json(const DatasetEvaluation& evaluation);

}  // namespace drawerbench::vision
