#include "core/vision/evaluation.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "core/common/input_error.hpp"
#include "core/sim/dataset.hpp"

namespace drawerbench::vision {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kDeg = std::numbers::pi / 180.0;

// A drawer front 1 m in front of the camera, looked at straight on: x_A = +z_C (into the
// cabinet), z_A = -y_C (up in the image), y_A = z_A x x_A.
GroundTruth front_truth() {
  GroundTruth gt;
  gt.cls = ArticulationClass::kDrawer;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitZ();
  R.col(2) = -Eigen::Vector3d::UnitY();
  R.col(1) = R.col(2).cross(R.col(0));
  gt.T_C_A.topLeftCorner<3, 3>() = R;
  gt.T_C_A.block<3, 1>(0, 3) = Eigen::Vector3d(0.1, 0.05, 1.0);
  gt.width_m = 0.5;
  gt.height_m = 0.2;
  gt.states = {0.0, 0.0, 0.05, 0.15, 0.2};
  // The handle 3 cm in front of the face, 4 cm above the front's centre.
  gt.handle_C = Eigen::Vector3d(gt.T_C_A.block<3, 1>(0, 3) + R * Eigen::Vector3d(-0.03, 0, 0.04));
  return gt;
}

// A detection that matches the truth exactly (handle included).
DetectionResult exact(const GroundTruth& gt) {
  DetectionResult d;
  d.cls = gt.cls;
  d.confidence = 0.9;
  d.T_C_A = gt.T_C_A;
  d.width_m = gt.width_m;
  d.height_m = gt.height_m;
  d.handle_C = gt.handle_C;
  for (double s : gt.states) d.states_m.push_back(s - gt.states.front());
  return d;
}

Eigen::Vector3d axis_of(const Eigen::Matrix4d& T, int col) { return T.block<3, 1>(0, col); }

// The detection rotated about the front's own z_A by `deg` (the opening axis turns in yaw).
DetectionResult yawed(const GroundTruth& gt, double deg) {
  DetectionResult d = exact(gt);
  const Eigen::Matrix3d turn(Eigen::AngleAxisd(deg * kDeg, axis_of(gt.T_C_A, 2)));
  d.T_C_A.topLeftCorner<3, 3>() = turn * gt.T_C_A.topLeftCorner<3, 3>();
  return d;
}

TEST(CompareDetection, AnExactDetectionIsASuccess) {
  const GroundTruth gt = front_truth();
  const SampleErrors e = compare_detection(exact(gt), gt);
  EXPECT_TRUE(e.answered);
  EXPECT_TRUE(e.class_correct);
  EXPECT_TRUE(e.success);
  EXPECT_FALSE(e.confident_wrong);
  EXPECT_NEAR(e.position_error_m, 0.0, 1e-12);
  EXPECT_NEAR(e.axis_error_deg, 0.0, 1e-6);
  EXPECT_NEAR(e.size_error_m, 0.0, 1e-12);
  EXPECT_NEAR(e.handle_height_error_m, 0.0, 1e-12);
  EXPECT_NEAR(e.handle_depth_error_m, 0.0, 1e-12);
  ASSERT_TRUE(e.state_error.has_value());
  EXPECT_NEAR(*e.state_error, 0.0, 1e-12);
}

TEST(CompareDetection, AKnownRotationGivesItsAxisError) {
  const GroundTruth gt = front_truth();
  for (double deg : {1.0, 2.5, 5.0, 30.0, 90.0, 180.0}) {
    const SampleErrors e = compare_detection(yawed(gt, deg), gt);
    EXPECT_NEAR(e.axis_error_deg, deg, 1e-6) << deg;
    EXPECT_NEAR(e.position_error_m, 0.0, 1e-12) << "the origin did not move";
    EXPECT_EQ(e.success, deg <= 3.0) << deg;
  }
  // A roll about x_A leaves the opening axis where it is.
  DetectionResult rolled = exact(gt);
  rolled.T_C_A.topLeftCorner<3, 3>() =
      Eigen::Matrix3d(Eigen::AngleAxisd(20 * kDeg, axis_of(gt.T_C_A, 0))) *
      gt.T_C_A.topLeftCorner<3, 3>();
  EXPECT_NEAR(compare_detection(rolled, gt).axis_error_deg, 0.0, 1e-6);
}

TEST(CompareDetection, HandleHeightAndDepthAlongTheTrueAxes) {
  const GroundTruth gt = front_truth();
  const Eigen::Vector3d x = axis_of(gt.T_C_A, 0), y = axis_of(gt.T_C_A, 1),
                        z = axis_of(gt.T_C_A, 2);
  DetectionResult d = exact(gt);
  *d.handle_C += 0.008 * z + 0.006 * x + 0.05 * y;  // sideways does not count
  SampleErrors e = compare_detection(d, gt);
  EXPECT_TRUE(e.handle_detected);
  EXPECT_NEAR(e.handle_height_error_m, 0.008, 1e-12);
  EXPECT_NEAR(e.handle_depth_error_m, 0.006, 1e-12);
  EXPECT_TRUE(e.success);
  *d.handle_C += 0.004 * z;  // 1.2 cm too high
  e = compare_detection(d, gt);
  EXPECT_NEAR(e.handle_height_error_m, 0.012, 1e-12);
  EXPECT_FALSE(e.success);
  EXPECT_TRUE(e.confident_wrong);  // confidence 0.9

  // Without a detected handle the robot grasps at the front centre: its height against the
  // true handle (4 cm above the centre), its depth as the front face's.
  d = exact(gt);
  d.handle_C.reset();
  d.T_C_A.block<3, 1>(0, 3) += 0.007 * x;
  e = compare_detection(d, gt);
  EXPECT_FALSE(e.handle_detected);
  EXPECT_NEAR(e.handle_height_error_m, 0.04, 1e-12);
  EXPECT_NEAR(e.handle_depth_error_m, 0.007, 1e-12);
  EXPECT_NEAR(e.position_error_m, 0.007, 1e-12);
  EXPECT_FALSE(e.success);
  // A truth whose handle is at the front's centre height: the same detection succeeds.
  GroundTruth centred = gt;
  centred.handle_C = axis_of(gt.T_C_A, 3) - 0.03 * x;
  EXPECT_TRUE(compare_detection(d, centred).success);
}

TEST(CompareDetection, SizeLimitsAreTwoCentimetres) {
  const GroundTruth gt = front_truth();
  DetectionResult d = exact(gt);
  d.width_m += 0.019;
  d.height_m -= 0.01;
  SampleErrors e = compare_detection(d, gt);
  EXPECT_NEAR(e.width_error_m, 0.019, 1e-12);
  EXPECT_NEAR(e.height_error_m, 0.01, 1e-12);
  EXPECT_NEAR(e.size_error_m, 0.019, 1e-12);
  EXPECT_TRUE(e.success);
  d.height_m -= 0.015;
  e = compare_detection(d, gt);
  EXPECT_NEAR(e.size_error_m, 0.025, 1e-12);
  EXPECT_FALSE(e.success);
}

TEST(CompareDetection, ADoorsHingeMustBeOnItsSideOfTheFront) {
  // A door 50 cm wide hinged at its left edge (+y_A), the true hinge 2 cm behind the face.
  GroundTruth gt = front_truth();
  gt.cls = ArticulationClass::kDoor;
  gt.states = {0.0, 0.0, 0.3, 0.6};
  const Eigen::Vector3d x = axis_of(gt.T_C_A, 0), y = axis_of(gt.T_C_A, 1),
                        o = axis_of(gt.T_C_A, 3);
  gt.hinge_point_C = o + 0.25 * y + 0.02 * x;
  gt.hinge_axis_C = axis_of(gt.T_C_A, 2);
  DetectionResult d = exact(gt);
  d.states_m.clear();
  for (double s : gt.states) d.states_rad.push_back(s);
  // In the front's plane at the same edge: its depth is not counted.
  d.hinge_point_C = o + 0.25 * y + 0.1 * axis_of(gt.T_C_A, 2);
  SampleErrors e = compare_detection(d, gt);
  ASSERT_TRUE(e.hinge_error_m.has_value());
  EXPECT_NEAR(*e.hinge_error_m, 0.0, 1e-12);
  EXPECT_TRUE(e.success);
  d.hinge_point_C = o + 0.225 * y;  // 2.5 cm in from the edge
  e = compare_detection(d, gt);
  EXPECT_NEAR(*e.hinge_error_m, 0.025, 1e-12);
  EXPECT_TRUE(e.success);
  // The same door hinged at its other edge opens the other way: every other error is zero.
  d.hinge_point_C = o - 0.25 * y;
  e = compare_detection(d, gt);
  EXPECT_NEAR(*e.hinge_error_m, 0.5, 1e-12);
  EXPECT_FALSE(e.success);
  EXPECT_TRUE(e.confident_wrong);
  d.hinge_point_C.reset();
  e = compare_detection(d, gt);
  EXPECT_TRUE(std::isinf(*e.hinge_error_m));
  EXPECT_FALSE(e.success);
  // Drawers have none.
  EXPECT_FALSE(compare_detection(exact(front_truth()), front_truth()).hinge_error_m.has_value());
}

TEST(CompareDetection, UnknownIsNeitherSuccessNorConfidentWrong) {
  const GroundTruth gt = front_truth();
  DetectionResult d;
  d.cls = ArticulationClass::kUnknown;
  d.confidence = 0.95;
  const SampleErrors e = compare_detection(d, gt);
  EXPECT_FALSE(e.answered);
  EXPECT_FALSE(e.class_correct);
  EXPECT_FALSE(e.success);
  EXPECT_FALSE(e.confident_wrong);
  EXPECT_TRUE(std::isnan(e.position_error_m));
  EXPECT_FALSE(e.state_error.has_value());
}

TEST(CompareDetection, WrongClassIsConfidentWrongOnlyAboveTheThreshold) {
  const GroundTruth gt = front_truth();
  DetectionResult d = exact(gt);
  d.cls = ArticulationClass::kDoor;
  d.confidence = 0.5;
  SampleErrors e = compare_detection(d, gt);
  EXPECT_FALSE(e.class_correct);
  EXPECT_FALSE(e.success);
  EXPECT_TRUE(e.confident_wrong);
  EXPECT_NEAR(e.axis_error_deg, 0.0, 1e-6) << "geometry is still compared";
  EXPECT_FALSE(e.state_error.has_value()) << "states of another class are not comparable";
  d.confidence = 0.49;
  EXPECT_FALSE(compare_detection(d, gt).confident_wrong);
  EvaluationThresholds strict;
  strict.confident = 0.4;
  EXPECT_TRUE(compare_detection(d, gt, strict).confident_wrong);
}

TEST(CompareDetection, NonFiniteAnswersAreInfinitelyWrong) {
  const GroundTruth gt = front_truth();
  DetectionResult d = exact(gt);
  d.T_C_A(0, 3) = std::numeric_limits<double>::quiet_NaN();
  d.T_C_A(0, 0) = std::numeric_limits<double>::quiet_NaN();
  const SampleErrors e = compare_detection(d, gt);
  EXPECT_TRUE(std::isinf(e.position_error_m));
  EXPECT_TRUE(std::isinf(e.axis_error_deg));
  EXPECT_FALSE(e.success);
}

TEST(CompareDetection, StateErrorIsTheMedianRelativeToTheFirstFrame) {
  GroundTruth gt = front_truth();
  gt.states = {0.10, 0.10, 0.15, 0.25, 0.30};  // absolute: opened from 10 cm
  DetectionResult d = exact(gt);
  // Relative to the first frame the truth is 0, 0, 0.05, 0.15, 0.20.
  d.states_m = {0.0, 0.01, 0.07, 0.18, std::numeric_limits<double>::quiet_NaN()};
  const SampleErrors e = compare_detection(d, gt);
  ASSERT_TRUE(e.state_error.has_value());
  EXPECT_NEAR(*e.state_error, 0.015, 1e-12);  // median of 0, 0.01, 0.02, 0.03 (NaN skipped)

  GroundTruth door = front_truth();
  door.cls = ArticulationClass::kDoor;
  door.states = {0.0, 0.2, 0.6, 1.0};
  DetectionResult dd = exact(door);
  dd.states_m.clear();
  dd.states_rad = {0.0, 0.25, 0.5, 1.1};
  const SampleErrors de = compare_detection(dd, door);
  ASSERT_TRUE(de.state_error.has_value());
  EXPECT_NEAR(*de.state_error, 0.075, 1e-12);  // median of 0, 0.05, 0.1, 0.1
}

TEST(Percentiles, MedianAndP95InterpolateLinearly) {
  EXPECT_FALSE(median_of({}).has_value());
  EXPECT_DOUBLE_EQ(*median_of({5.0, 1.0, 3.0}), 3.0);
  EXPECT_DOUBLE_EQ(*median_of({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_DOUBLE_EQ(*percentile_of({1, 2, 3, 4, 5}, 95.0), 4.8);
  EXPECT_DOUBLE_EQ(*percentile_of({7.0}, 95.0), 7.0);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(*median_of({1.0, inf, 2.0}), 2.0);
  EXPECT_TRUE(std::isinf(*percentile_of({1.0, inf, 2.0}, 95.0)));
}

TEST(ConditionGroups, CutOffs) {
  DatasetSampleInfo info;
  info.view = "left";
  info.distance_m = 0.79;
  auto g = condition_groups(info, 0.3, 0.3);  // 0.09 m²
  EXPECT_EQ(g, (std::vector<std::string>{"viewpoint_left", "distance_near", "size_small",
                                         "occlusion_none", "lighting_normal"}));
  info.distance_m = 0.8;
  info.clutter = true;
  info.dark_front = true;
  g = condition_groups(info, 0.5, 0.2);  // 0.10 m²
  EXPECT_EQ(g, (std::vector<std::string>{"viewpoint_left", "distance_mid", "size_medium",
                                         "occlusion_occluded", "lighting_low"}));
  info.distance_m = 1.2;
  info.clutter = false;
  info.distractor = true;
  info.dark_front = false;
  info.low_light = true;
  g = condition_groups(info, 0.8, 0.25);  // 0.20 m²
  EXPECT_EQ(g[1], "distance_mid");
  EXPECT_EQ(g[2], "size_large");
  EXPECT_EQ(g[3], "occlusion_occluded");
  EXPECT_EQ(g[4], "lighting_low");
  info.distance_m = 1.21;
  EXPECT_EQ(condition_groups(info, 0.8, 0.25)[1], "distance_far");
}

TEST(UpInCamera, FromTheCapturePoseAndTheMount) {
  EXPECT_TRUE(up_in_camera({0, 0, 0, 0, 0, 0}, Eigen::Matrix4d::Identity())
                  .isApprox(Eigen::Vector3d::UnitZ()));
  // Flange upside down (pi about x): base up is the flange's -z.
  EXPECT_TRUE(up_in_camera({0.4, 0.1, 0.3, std::numbers::pi, 0, 0}, Eigen::Matrix4d::Identity())
                  .isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  // A camera mounted turned +90 degrees about the flange's x: the camera's +y is the flange's +z.
  Eigen::Matrix4d mount = Eigen::Matrix4d::Identity();
  mount.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(up_in_camera({0, 0, 0, 0, 0, 0}, mount).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  // The TCP turned -90 degrees about the base's x undoes the mount's turn: R_B_C = I.
  EXPECT_TRUE(up_in_camera({0, 0, 0, -std::numbers::pi / 2, 0, 0}, mount)
                  .isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  // Turned +90 degrees instead: R_B_C = Rx(180), base up is the camera's -z.
  EXPECT_TRUE(up_in_camera({0, 0, 0, std::numbers::pi / 2, 0, 0}, mount)
                  .isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
}

SampleEvaluation made(const std::string& dir, bool success, bool answered, double pos, double state,
                      const std::string& error = {}) {
  SampleEvaluation s;
  s.info.dir = dir;
  s.truth = ArticulationClass::kDrawer;
  s.groups = {"viewpoint_front", success ? "distance_near" : "distance_far"};
  s.error = error;
  s.errors.answered = answered;
  s.errors.class_correct = answered;
  s.errors.success = success;
  s.errors.confident_wrong = answered && !success;
  s.errors.confidence = 0.8;
  s.errors.position_error_m = answered ? pos : std::numeric_limits<double>::quiet_NaN();
  s.errors.axis_error_deg = answered ? pos * 100 : std::numeric_limits<double>::quiet_NaN();
  s.errors.size_error_m = answered ? pos / 2 : std::numeric_limits<double>::quiet_NaN();
  if (answered) s.errors.state_error = state;
  return s;
}

TEST(Aggregate, RatesOverAllSamplesMediansOverAnswers) {
  DatasetEvaluation ev;
  ev.samples.push_back(made("a", true, true, 0.004, 0.002));
  ev.samples.push_back(made("b", true, true, 0.006, 0.004));
  ev.samples.push_back(made("c", false, true, 0.2, 0.1));
  ev.samples.push_back(made("d", false, false, 0, 0));              // unknown
  ev.samples.push_back(made("e", false, false, 0, 0, "bad meta"));  // did not load
  summarise(ev);
  const GroupMetrics& m = ev.overall;
  EXPECT_EQ(m.count, 5);
  EXPECT_EQ(m.errors, 1);
  EXPECT_EQ(m.answered, 3);
  EXPECT_DOUBLE_EQ(m.success_rate, 0.4);
  EXPECT_DOUBLE_EQ(m.class_accuracy, 0.6);
  EXPECT_DOUBLE_EQ(m.confident_wrong_rate, 0.2);
  EXPECT_DOUBLE_EQ(*m.median_position_error_m, 0.006);
  EXPECT_NEAR(*m.p95_position_error_m, 0.006 + 0.9 * (0.2 - 0.006), 1e-12);
  EXPECT_DOUBLE_EQ(*m.median_axis_error_deg, 0.6);
  EXPECT_DOUBLE_EQ(*m.median_size_error_m, 0.003);
  EXPECT_DOUBLE_EQ(*m.median_state_error_m, 0.004);
  EXPECT_FALSE(m.median_state_error_deg.has_value());
  ASSERT_EQ(ev.groups.size(), 3u);
  EXPECT_EQ(ev.groups.at("viewpoint_front").count, 5);
  EXPECT_EQ(ev.groups.at("distance_near").count, 2);
  EXPECT_DOUBLE_EQ(ev.groups.at("distance_near").success_rate, 1.0);
  EXPECT_EQ(ev.groups.at("distance_far").count, 3);
  EXPECT_DOUBLE_EQ(ev.groups.at("distance_far").success_rate, 0.0);
  EXPECT_FALSE(ev.groups.at("distance_far").median_state_error_deg.has_value());
}

TEST(EvaluationJson, HasTheIssuesKeysOverallAndPerGroup) {
  DatasetEvaluation ev;
  ev.samples.push_back(made("a", true, true, 0.004, 0.002));
  ev.samples.push_back(made("d", false, false, 0, 0));
  summarise(ev);
  const json j = evaluation_json(ev);
  ASSERT_TRUE(j.contains("overall"));
  ASSERT_TRUE(j.contains("groups"));
  ASSERT_TRUE(j["groups"].contains("distance_far"));
  for (const json* g :
       {&j["overall"], &j["groups"]["viewpoint_front"], &j["groups"]["distance_far"]}) {
    for (const char* key :
         {"count", "success_rate", "class_accuracy", "confident_wrong_rate",
          "median_position_error_m", "p95_position_error_m", "median_axis_error_deg",
          "p95_axis_error_deg", "median_size_error_m", "median_state_error_m"}) {
      EXPECT_TRUE(g->contains(key)) << key;
    }
  }
  EXPECT_EQ(j["overall"]["count"], 2);
  EXPECT_DOUBLE_EQ(j["overall"]["success_rate"].get<double>(), 0.5);
  // distance_far holds only the unknown answer: no geometry, so null medians.
  EXPECT_TRUE(j["groups"]["distance_far"]["median_position_error_m"].is_null());
  EXPECT_DOUBLE_EQ(j["thresholds"]["confident"].get<double>(), 0.5);
  ASSERT_EQ(j["samples"].size(), 2u);
  EXPECT_TRUE(j["samples"][1]["position_error_m"].is_null());
  // The document survives a round trip through text (no NaN or Infinity written).
  EXPECT_EQ(json::parse(j.dump()), j);
}

// ---------------------------------------------------------------- files

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("drawerbench_eval_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

json matrix(const Eigen::Matrix4d& m) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

json truth_json() {
  const GroundTruth gt = front_truth();
  return {{"class", "drawer"},
          {"part", "cabinet/drawer0"},
          {"T_C_A", matrix(gt.T_C_A)},
          {"width_m", gt.width_m},
          {"height_m", gt.height_m},
          {"handle_C", {gt.handle_C->x(), gt.handle_C->y(), gt.handle_C->z()}},
          {"T_T_C", matrix(Eigen::Matrix4d::Identity())},
          {"states_m", gt.states},
          {"frames", json::array()},
          {"labels", json::array()}};
}

std::string expect_input_error(const fs::path& file, const json& doc) {
  write(file, doc.dump());
  try {
    (void)read_ground_truth(file);
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), file.string());
    return e.field();
  }
  ADD_FAILURE() << "accepted " << doc.dump();
  return {};
}

TEST(GroundTruthFile, ReadsWhatTheSimulatorWrites) {
  TempDir t;
  write(t.path / "gt.json", truth_json().dump());
  const GroundTruth gt = read_ground_truth(t.path / "gt.json");
  EXPECT_EQ(gt.cls, ArticulationClass::kDrawer);
  EXPECT_EQ(gt.part, "cabinet/drawer0");
  EXPECT_TRUE(gt.T_C_A.isApprox(front_truth().T_C_A));
  EXPECT_DOUBLE_EQ(gt.width_m, 0.5);
  EXPECT_EQ(gt.states.size(), 5u);
  ASSERT_TRUE(gt.handle_C.has_value());
}

TEST(GroundTruthFile, BadFilesNameTheFileAndField) {
  TempDir t;
  const fs::path f = t.path / "ground_truth.json";
  try {
    (void)read_ground_truth(f);
    ADD_FAILURE() << "a missing file was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), f.string());
  }
  json j = truth_json();
  j["class"] = "cupboard";
  EXPECT_EQ(expect_input_error(f, j), "class");
  j = truth_json();
  j["T_C_A"][0][0] = 2.0;  // not a rotation
  EXPECT_EQ(expect_input_error(f, j), "T_C_A");
  j = truth_json();
  j["T_C_A"][3] = {0, 0, 1, 1};
  EXPECT_EQ(expect_input_error(f, j), "T_C_A");
  j = truth_json();
  j["T_T_C"][1] = {0, 1};
  EXPECT_EQ(expect_input_error(f, j), "T_T_C[1]");
  j = truth_json();
  j.erase("states_m");
  EXPECT_EQ(expect_input_error(f, j), "states_m");
  j = truth_json();
  j["class"] = "door";  // a door with drawer states
  EXPECT_EQ(expect_input_error(f, j), "states_m");
  j = truth_json();
  j["width_m"] = -0.5;
  EXPECT_EQ(expect_input_error(f, j), "width_m");
  j = truth_json();
  j["states_m"][2] = "x";
  EXPECT_EQ(expect_input_error(f, j), "states_m[2]");
  j = truth_json();
  j["handle_c"] = {0, 0, 0};  // misspelt
  EXPECT_EQ(expect_input_error(f, j), "handle_c");
  write(f, "{\"class\": \"drawer\",");
  EXPECT_THROW((void)read_ground_truth(f), InputError);
}

json index_json() {
  return {{"format", "drawerbench-dataset"},
          {"version", 1},
          {"preset", "mixed"},
          {"seed", 3},
          {"samples",
           {{{"dir", "000000"},
             {"part", "cabinet/drawer0"},
             {"class", "drawer"},
             {"view", "front"},
             {"distance_m", 0.9},
             {"azimuth_deg", 1.0},
             {"elevation_deg", 2.0},
             {"fronts", 2},
             {"dark_front", false},
             {"low_light", true},
             {"clutter", false},
             {"distractor", true}}}}};
}

TEST(DatasetIndexFile, ReadsAndRejects) {
  TempDir t;
  try {
    (void)read_dataset_index(t.path);
    ADD_FAILURE() << "a missing index.json was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), (t.path / "index.json").string());
  }
  write(t.path / "index.json", index_json().dump());
  const DatasetIndex index = read_dataset_index(t.path);
  EXPECT_EQ(index.preset, "mixed");
  EXPECT_EQ(index.seed, 3u);
  ASSERT_EQ(index.samples.size(), 1u);
  EXPECT_EQ(index.samples[0].view, "front");
  EXPECT_EQ(index.samples[0].fronts, 2);
  EXPECT_TRUE(index.samples[0].low_light);
  EXPECT_TRUE(index.samples[0].distractor);
  EXPECT_FALSE(index.samples[0].clutter);

  const auto field_of = [&](const json& doc) -> std::string {
    write(t.path / "index.json", doc.dump());
    try {
      (void)read_dataset_index(t.path);
    } catch (const InputError& e) {
      return e.field();
    }
    return "accepted";
  };
  json j = index_json();
  j["samples"][0]["dir"] = "../elsewhere";
  EXPECT_EQ(field_of(j), "samples[0].dir");
  j = index_json();
  j["samples"][0]["clutter"] = "no";
  EXPECT_EQ(field_of(j), "samples[0].clutter");
  j = index_json();
  j["format"] = "drawerbench-demonstration";
  EXPECT_EQ(field_of(j), "format");
  j = index_json();
  j["samples"][0].erase("distance_m");
  EXPECT_EQ(field_of(j), "samples[0].distance_m");
  j = index_json();
  j["samples"][0]["view"] = "../x";
  EXPECT_EQ(field_of(j), "samples[0].view");
}

TEST(EvaluateDataset, MissingGroundTruthIsAnInputErrorNamingIt) {
  TempDir t;
  write(t.path / "index.json", index_json().dump());
  try {
    (void)evaluate_dataset(t.path, {});
    ADD_FAILURE() << "evaluated without ground truth";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), (t.path / "000000" / "ground_truth.json").string());
  }
}

TEST(EvaluateDataset, ABrokenDemonstrationIsARecordedFailure) {
  TempDir t;
  write(t.path / "index.json", index_json().dump());
  write(t.path / "000000" / "ground_truth.json", truth_json().dump());
  write(t.path / "000000" / "meta.json", "{\"format\": \"drawerbench-demonstration\"");
  int calls = 0;
  const DatasetEvaluation ev =
      evaluate_dataset(t.path, {}, [&](const SampleEvaluation&) { ++calls; });
  EXPECT_EQ(calls, 1);
  ASSERT_EQ(ev.samples.size(), 1u);
  EXPECT_NE(ev.samples[0].error.find("meta.json"), std::string::npos) << ev.samples[0].error;
  EXPECT_EQ(ev.overall.count, 1);
  EXPECT_EQ(ev.overall.errors, 1);
  EXPECT_DOUBLE_EQ(ev.overall.success_rate, 0.0);
  EXPECT_DOUBLE_EQ(ev.overall.confident_wrong_rate, 0.0);
  // Its groups come from the index and the ground truth (0.1 m² front).
  EXPECT_EQ(ev.groups.at("distance_mid").errors, 1);
  EXPECT_EQ(ev.groups.at("size_medium").count, 1);
  EXPECT_EQ(ev.groups.at("lighting_low").count, 1);
  EXPECT_EQ(ev.groups.at("occlusion_occluded").count, 1);
  EXPECT_FALSE(evaluation_json(ev)["samples"][0]["error"].is_null());
}

TEST(EvaluateDataset, IndexAndGroundTruthMustAgreeOnTheClass) {
  TempDir t;
  json idx = index_json();
  idx["samples"][0]["class"] = "door";
  write(t.path / "index.json", idx.dump());
  write(t.path / "000000" / "ground_truth.json", truth_json().dump());
  EXPECT_THROW((void)evaluate_dataset(t.path, {}), InputError);
}

// The simulator's ground truth and the up-vector formula agree: for the generated cabinets the
// front's z_A is the base's +z, so up_in_camera(tcp_pose, T_T_C) must be T_C_A's third column.
TEST(EvaluateDataset, SimulatorGroundTruthAndUpVectorAgree) {
  TempDir t;
  ASSERT_EQ(sim::write_dataset(t.path / "ds", "mixed", 2, 5, 5), 2);
  const DatasetIndex index = read_dataset_index(t.path / "ds");
  ASSERT_EQ(index.samples.size(), 2u);
  for (const auto& s : index.samples) {
    const GroundTruth gt = read_ground_truth(t.path / "ds" / s.dir / "ground_truth.json");
    const auto meta = recording::read_demonstration_meta(t.path / "ds" / s.dir);
    ASSERT_FALSE(meta.frames.empty());
    const Eigen::Vector3d up = up_in_camera(meta.frames.front().tcp_pose, gt.T_T_C);
    EXPECT_TRUE(up.isApprox(gt.T_C_A.block<3, 1>(0, 2), 1e-6))
        << s.dir << ": " << up.transpose() << " vs " << gt.T_C_A.block<3, 1>(0, 2).transpose();
    EXPECT_EQ(gt.states.size(), meta.frames.size());
  }
  // Evaluated end to end (load, detect, compare): every sample runs, nothing is an error.
  const DatasetEvaluation ev = evaluate_dataset(t.path / "ds", {}, {}, 1);
  ASSERT_EQ(ev.samples.size(), 1u);
  EXPECT_TRUE(ev.samples[0].error.empty()) << ev.samples[0].error;
  EXPECT_EQ(ev.overall.count, 1);
  EXPECT_EQ(ev.samples[0].groups.size(), 5u);
}

}  // namespace
}  // namespace drawerbench::vision
