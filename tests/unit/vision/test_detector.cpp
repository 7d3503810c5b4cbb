// The detector, the state estimator, the model file and the PLY export on demonstrations the
// simulated camera records (with ground truth), and on broken input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/common/input_error.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/sim/dataset.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/sim_camera.hpp"
#include "core/vision/detector.hpp"
#include "core/vision/evaluation.hpp"
#include "core/vision/model_json.hpp"
#include "core/vision/ply_export.hpp"

using namespace drawerbench;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("drawerbench_vision_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

struct Truth {
  nlohmann::json json;
  Eigen::Matrix4d T_C_A;
  Eigen::Matrix4d T_T_C;
};

Truth truth_of(const std::string& text) {
  Truth t;
  t.json = nlohmann::json::parse(text);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      t.T_C_A(r, c) = t.json["T_C_A"][static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
      t.T_T_C(r, c) = t.json["T_T_C"][static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
    }
  }
  return t;
}

// "Up" as the robot knows it: base +z seen from the camera (capture pose and camera mount).
Eigen::Vector3d up_in_camera(const vision::DepthSequence& seq, const Truth& t) {
  const Eigen::Isometry3d T_B_T =
      geometry::to_isometry(geometry::UrPose::from_array(seq.tcp_poses.front()));
  const Eigen::Matrix3d R_B_C = T_B_T.rotation() * t.T_T_C.block<3, 3>(0, 0);
  return R_B_C.transpose() * Eigen::Vector3d::UnitZ();
}

// A demonstration of the thesis cabinet's lower drawer from the robot's recording pose.
struct Recorded {
  fs::path dir;
  Truth truth;
  vision::DepthSequence seq;
};

Recorded record(const std::string& name, const std::string& scenario, const std::string& part,
                double opening, bool close_again) {
  Recorded r;
  r.dir = temp_dir(name);
  sim::DemoOptions o;
  o.part = part;
  o.frames = 16;
  o.opening = opening;
  o.close_again = close_again;
  r.truth = truth_of(sim::write_demonstration(sim::builtin_scenario(scenario), o, r.dir));
  r.seq = vision::load_depth_sequence(r.dir);
  return r;
}

// The detection's errors against the recording's ground truth, and a line describing them.
vision::SampleErrors errors_of(const Recorded& rec, const vision::DetectionResult& m) {
  return vision::compare_detection(m, vision::read_ground_truth(rec.dir / "ground_truth.json"));
}
std::string describe(const vision::SampleErrors& e) {
  return "axis " + std::to_string(e.axis_error_deg) + " deg, width " +
         std::to_string(e.width_error_m) + " m, height " + std::to_string(e.height_error_m) +
         " m, grasp height " + std::to_string(e.handle_height_error_m) + " m, depth " +
         std::to_string(e.handle_depth_error_m) + " m" +
         (e.hinge_error_m ? ", hinge " + std::to_string(*e.hinge_error_m) + " m" : "");
}

// Detection with "up" as the robot knows it.
vision::DetectionResult detect_with_up(const Recorded& rec) {
  vision::DetectorOptions opt;
  opt.up_in_camera = up_in_camera(rec.seq, rec.truth);
  return vision::detect(rec.seq, opt);
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

TEST(Detector, FindsTheThesisDrawerItsFrameSizeStatesAndHandle) {
  const Recorded rec = record("thesis", "thesis_two_drawers", "cabinet/lower", 0.2, false);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  EXPECT_GT(m.confidence, 0.5);
  const Eigen::Matrix4d& T = rec.truth.T_C_A;
  EXPECT_LT((m.T_C_A.block<3, 1>(0, 3) - T.block<3, 1>(0, 3)).norm(), 0.01);
  EXPECT_LT(angle_deg(m.T_C_A.block<3, 1>(0, 0), T.block<3, 1>(0, 0)), 2.0);
  EXPECT_LT(angle_deg(m.T_C_A.block<3, 1>(0, 2), T.block<3, 1>(0, 2)), 2.0);  // z_A is up
  EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.01);
  EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.01);
  EXPECT_LT(m.opening_direction_C.dot(T.block<3, 1>(0, 0)), -0.99);  // opens towards -x_A
  const auto& states = rec.truth.json["states_m"];
  ASSERT_EQ(m.states_m.size(), states.size());
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_NEAR(m.states_m[k], states[k].get<double>(), 0.01) << "frame " << k;
  }
  ASSERT_TRUE(m.handle_C.has_value());
  const Eigen::Vector3d handle(rec.truth.json["handle_C"][0], rec.truth.json["handle_C"][1],
                               rec.truth.json["handle_C"][2]);
  EXPECT_LT((*m.handle_C - handle).norm(), 0.015);
  ASSERT_FALSE(m.hypotheses.empty());
  EXPECT_EQ(m.hypotheses.front().verdict, "chosen");
  // The chosen hypothesis carries the model it is, so accepting it gives the same geometry.
  const vision::Hypothesis& chosen = m.hypotheses.front();
  EXPECT_TRUE(chosen.T_C_A.isApprox(m.T_C_A, 1e-12));
  EXPECT_EQ(chosen.states, m.states_m);
  ASSERT_TRUE(chosen.handle_C.has_value());
  EXPECT_TRUE(chosen.handle_C->isApprox(*m.handle_C, 1e-12));
  const vision::DetectionResult accepted = vision::accept_hypothesis(m, 0);
  EXPECT_EQ(accepted.cls, m.cls);
  EXPECT_TRUE(accepted.T_C_A.isApprox(m.T_C_A, 1e-12));
  EXPECT_EQ(accepted.states_m, m.states_m);
  EXPECT_EQ(accepted.accepted_hypothesis, 0);
  EXPECT_EQ(accepted.hypotheses.front().verdict, "accepted by the operator");

  // Single-frame state estimation agrees with the truth in every frame.
  for (std::size_t k = 0; k < states.size(); k += 3) {
    const vision::StateEstimate e = vision::estimate_state(m, rec.seq, static_cast<int>(k));
    ASSERT_TRUE(e.valid) << e.reason;
    EXPECT_NEAR(e.state, states[k].get<double>(), 0.01) << "frame " << k;
    EXPECT_GT(e.confidence, 0.0);
  }
  EXPECT_THROW(vision::estimate_state(m, rec.seq, 99), std::invalid_argument);

  // The model file round-trips, and the PLY export writes every frame with the outline.
  const fs::path model_path = rec.dir / "model.json";
  std::ofstream(model_path) << vision::model_to_json(m).dump();
  const vision::DetectionResult back = vision::read_model(model_path);
  EXPECT_EQ(back.cls, m.cls);
  EXPECT_TRUE(back.T_C_A.isApprox(m.T_C_A, 1e-12));
  EXPECT_EQ(back.states_m, m.states_m);
  ASSERT_EQ(back.hypotheses.size(), m.hypotheses.size());
  EXPECT_EQ(back.hypotheses.front().states, chosen.states);
  EXPECT_TRUE(back.hypotheses.front().T_C_A.isApprox(chosen.T_C_A, 1e-12));
  EXPECT_EQ(back.hypotheses.front().verdict, "chosen");
  const fs::path ply = rec.dir / "ply";
  EXPECT_EQ(vision::export_ply(rec.dir, ply, &m), 16);
  std::ifstream first(ply / "frame_000000.ply", std::ios::binary);
  std::string header;
  std::getline(first, header);
  EXPECT_EQ(header, "ply");
  EXPECT_THROW(vision::export_ply(rec.dir, ply, &m), InputError);  // not empty any more
  fs::remove_all(rec.dir);
}

namespace {

// A detection whose choice (a drawer) the operator overrules with its runner-up (a door).
vision::DetectionResult two_hypotheses() {
  vision::DetectionResult d;
  d.cls = vision::ArticulationClass::kDrawer;
  d.confidence = 0.4;
  d.reason = "a plane moved along its normal";
  d.width_m = 0.5;
  d.height_m = 0.2;
  d.states_m = {0.0, 0.1, 0.2};
  vision::Hypothesis drawer;
  drawer.cls = vision::ArticulationClass::kDrawer;
  drawer.score = 10.0;
  drawer.width_m = 0.5;
  drawer.height_m = 0.2;
  drawer.states = d.states_m;
  drawer.verdict = "chosen";
  vision::Hypothesis door;
  door.cls = vision::ArticulationClass::kDoor;
  door.score = 6.0;
  door.width_m = 0.4;
  door.height_m = 0.7;
  door.T_C_A.block<3, 1>(0, 3) = Eigen::Vector3d(0.1, 0.2, 1.1);
  door.states = {0.0, 0.3, 0.6};
  door.hinge_point_C = Eigen::Vector3d(-0.1, 0.2, 1.1);
  door.hinge_axis_C = Eigen::Vector3d(0, 1, 0);
  door.handle_C = Eigen::Vector3d(0.25, 0.2, 1.08);
  door.verdict = "lower score than the chosen one";
  vision::Hypothesis noise;
  noise.verdict = "motion not articulated";
  d.hypotheses = {drawer, door, noise};
  return d;
}

}  // namespace

TEST(AcceptHypothesis, MakesTheOperatorsChoiceTheModel) {
  const vision::DetectionResult d = two_hypotheses();
  const vision::DetectionResult m = vision::accept_hypothesis(d, 1);
  EXPECT_EQ(m.cls, vision::ArticulationClass::kDoor);
  EXPECT_DOUBLE_EQ(m.width_m, 0.4);
  EXPECT_DOUBLE_EQ(m.height_m, 0.7);
  EXPECT_TRUE(m.T_C_A.isApprox(d.hypotheses[1].T_C_A));
  EXPECT_TRUE(m.opening_direction_C.isApprox(-Eigen::Vector3d::UnitX()));
  EXPECT_EQ(m.states_rad, d.hypotheses[1].states);
  EXPECT_TRUE(m.states_m.empty());
  ASSERT_TRUE(m.hinge_axis_C && m.hinge_point_C && m.handle_C);
  EXPECT_TRUE(m.handle_C->isApprox(*d.hypotheses[1].handle_C));
  EXPECT_DOUBLE_EQ(m.confidence, 1.0);
  EXPECT_NE(m.reason.find("accepted by the operator: hypothesis 1"), std::string::npos) << m.reason;
  EXPECT_EQ(m.accepted_hypothesis, 1);
  ASSERT_EQ(m.hypotheses.size(), 3u);
  EXPECT_EQ(m.hypotheses[0].verdict, "the detector's choice, set aside by the operator");
  EXPECT_EQ(m.hypotheses[1].verdict, "accepted by the operator");
  EXPECT_EQ(m.hypotheses[2].verdict, "motion not articulated");

  // The model file keeps the hypotheses, their models and the operator's choice.
  const fs::path dir = temp_dir("accept");
  fs::create_directories(dir);
  const fs::path path = dir / "model.json";
  std::ofstream(path) << vision::model_to_json(m).dump();
  const vision::DetectionResult back = vision::read_model(path);
  EXPECT_EQ(back.accepted_hypothesis, 1);
  ASSERT_EQ(back.hypotheses.size(), 3u);
  EXPECT_EQ(back.hypotheses[1].states, d.hypotheses[1].states);
  ASSERT_TRUE(back.hypotheses[1].hinge_axis_C.has_value());
  EXPECT_TRUE(back.hypotheses[1].hinge_axis_C->isApprox(*d.hypotheses[1].hinge_axis_C));
  EXPECT_TRUE(back.hypotheses[2].states.empty());
  // An index that names no hypothesis, and a hypothesis with a broken state, are clear errors.
  nlohmann::json bad = vision::model_to_json(m);
  bad["accepted_hypothesis"] = 7;
  std::ofstream(path) << bad.dump();
  try {
    vision::read_model(path);
    ADD_FAILURE() << "an accepted_hypothesis out of range was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "accepted_hypothesis");
  }
  bad = vision::model_to_json(m);
  bad["hypotheses"][1]["states"][1] = "open";
  std::ofstream(path) << bad.dump();
  try {
    vision::read_model(path);
    ADD_FAILURE() << "a state that is not a number was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "hypotheses[1].states[1]");
  }
  fs::remove_all(dir);
}

TEST(AcceptHypothesis, RefusesWhatCannotBeAModel) {
  vision::DetectionResult d = two_hypotheses();
  const auto refused = [&](int index, const std::string& words) {
    try {
      vision::accept_hypothesis(d, index);
      ADD_FAILURE() << "hypothesis " << index << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  refused(3, "does not exist: the detection has 3 (0..2)");
  refused(-1, "does not exist");
  refused(2, "not a drawer or a door");
  d.hypotheses[1].hinge_axis_C.reset();
  refused(1, "door without a hinge");
  d.hypotheses[0].states.clear();  // a file written before hypotheses carried their models
  refused(0, "no size or no states");
}

TEST(Detector, FollowsADrawerOpenedAndClosedAgain) {
  const Recorded rec = record("close", "thesis_two_drawers", "cabinet/upper", 0.25, true);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  const auto& states = rec.truth.json["states_m"];
  double peak = 0.0;
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_NEAR(m.states_m[k], states[k].get<double>(), 0.015) << "frame " << k;
    peak = std::max(peak, states[k].get<double>());
  }
  EXPECT_GT(peak, 0.1);
  EXPECT_NEAR(m.states_m.back(), 0.0, 0.015);  // closed again at the end
  fs::remove_all(rec.dir);
}

TEST(Detector, DoubtsADrawerThatCoversItsTravelInTwoSteps) {
  // A drawer pulled by hand speeds up and slows down over several frames. The same recording
  // with its frames replaced by the closed one, then the half-open one, then the open one
  // shows a front that moves out in two steps between frames, standing still around each (as
  // a box passing in front of a dark drawer did in a campaign's second look: taken for a
  // drawer with confidence 0.72). A step of more than 60 % of the travel was already "passing
  // by"; one of more than 40 %, still on either side, now halves the confidence, saying why.
  Recorded rec = record("two_steps", "thesis_two_drawers", "cabinet/upper", 0.15, false);
  const vision::DetectionResult smooth = detect_with_up(rec);
  ASSERT_EQ(smooth.cls, vision::ArticulationClass::kDrawer) << smooth.reason;
  EXPECT_EQ(smooth.reason.find("in one step"), std::string::npos) << smooth.reason;
  const auto& truth = rec.truth.json["states_m"];
  const int n = static_cast<int>(truth.size());
  const double top = truth[static_cast<std::size_t>(n - 1)].get<double>();
  int half = 0;
  for (int k = 0; k < n; ++k) {
    const double st = truth[static_cast<std::size_t>(k)].get<double>();
    const double best = truth[static_cast<std::size_t>(half)].get<double>();
    if (std::abs(st - 0.5 * top) < std::abs(best - 0.5 * top)) half = k;
  }
  ASSERT_GT(half, 0);
  const auto name = [](int k) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%06d.png", k);
    return std::string(buf);
  };
  for (const char* kind : {"depth", "color"}) {
    const fs::path keep = rec.dir / "keep";
    fs::create_directories(keep);
    fs::copy_file(rec.dir / kind / name(half), keep / name(half));
    for (int k = 1; k < n; ++k) {
      const int from = k < n / 3 ? 0 : k < 2 * n / 3 ? half : n - 1;
      if (from == k) continue;
      const fs::path src = from == half ? keep / name(half) : rec.dir / kind / name(from);
      fs::copy_file(src, rec.dir / kind / name(k), fs::copy_options::overwrite_existing);
    }
    fs::remove_all(keep);
  }
  rec.seq = vision::load_depth_sequence(rec.dir);
  const vision::DetectionResult stepped = detect_with_up(rec);
  ASSERT_EQ(stepped.cls, vision::ArticulationClass::kDrawer) << stepped.reason;
  EXPECT_NE(stepped.reason.find("in one step between two frames"), std::string::npos)
      << stepped.reason;
  EXPECT_LE(stepped.confidence, 0.5 * smooth.confidence + 1e-9);
  fs::remove_all(rec.dir);
}

TEST(Detector, RecognisesADoorAndItsHinge) {
  // A door of the `mixed` dataset preset (seed 7, sample 30: seen from the front, 0.76 m away).
  const sim::DatasetSample sample = sim::generate_sample("mixed", 7, 30);
  ASSERT_TRUE(sample.door);
  Recorded rec;
  rec.dir = temp_dir("door");
  sim::DemoOptions o = sample.demo;
  o.frames = 20;
  rec.truth = truth_of(sim::write_demonstration(sample.scenario, o, rec.dir));
  rec.seq = vision::load_depth_sequence(rec.dir);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << m.reason;
  ASSERT_TRUE(m.hinge_axis_C.has_value());
  const Eigen::Vector3d axis(rec.truth.json["hinge_axis_C"][0], rec.truth.json["hinge_axis_C"][1],
                             rec.truth.json["hinge_axis_C"][2]);
  EXPECT_LT(std::min(angle_deg(*m.hinge_axis_C, axis), angle_deg(-*m.hinge_axis_C, axis)), 3.0);
  const Eigen::Matrix4d& T = rec.truth.T_C_A;
  EXPECT_LT((m.T_C_A.block<3, 1>(0, 3) - T.block<3, 1>(0, 3)).norm(), 0.02);
  EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.02);
  EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.02);
  const auto& states = rec.truth.json["states_rad"];
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_NEAR(m.states_rad[k], states[k].get<double>(), 0.05) << "frame " << k;
  }
  fs::remove_all(rec.dir);
}

namespace {

// A sample of the `mixed` dataset preset, recorded with 20 frames like `drawerctl sim dataset`;
// with `closed_again`, pushed closed again before the person leaves, as a campaign records it.
Recorded record_sample(const std::string& name, std::uint64_t seed, int index,
                       bool closed_again = false,
                       const std::optional<kinematics::Joints>& q = std::nullopt) {
  const sim::DatasetSample sample = sim::generate_sample("mixed", seed, index);
  Recorded rec;
  rec.dir = temp_dir(name);
  sim::DemoOptions o = sample.demo;
  o.frames = 20;
  if (closed_again) o.close_again = true;
  if (q) o.q = q;
  rec.truth = truth_of(sim::write_demonstration(sample.scenario, o, rec.dir));
  rec.seq = vision::load_depth_sequence(rec.dir);
  return rec;
}

// A sample recorded (as record_sample does), detected with "up" and compared with its truth;
// its recording is removed when it goes out of scope, also when an assertion ends the test.
class Detected {
 public:
  Detected(const std::string& name, std::uint64_t seed, int index, bool closed_again = false)
      : rec(record_sample(name, seed, index, closed_again)),
        m(detect_with_up(rec)),
        e(errors_of(rec, m)) {}
  Detected(const Detected&) = delete;
  Detected& operator=(const Detected&) = delete;
  ~Detected() { fs::remove_all(rec.dir); }
  const Recorded rec;
  const vision::DetectionResult m;
  const vision::SampleErrors e;
};

}  // namespace

TEST(Detector, FindsADoorsHingeFromAllTheStatesItWasSeenIn) {
  // Seed 2026, sample 22: a door seen from the right (45 degrees off its normal), opened by 56
  // degrees in five frames; the hinge comes from every state seen (eight planes), each meeting
  // the closed door's plane in nearly the same line.
  const Recorded rec = record_sample("fast_door", 2026, 22);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << m.reason;
  ASSERT_TRUE(m.hinge_axis_C.has_value());
  const Eigen::Vector3d axis(rec.truth.json["hinge_axis_C"][0], rec.truth.json["hinge_axis_C"][1],
                             rec.truth.json["hinge_axis_C"][2]);
  EXPECT_LT(std::min(angle_deg(*m.hinge_axis_C, axis), angle_deg(-*m.hinge_axis_C, axis)), 3.0);
  EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.02);
  EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.02);
  const auto& states = rec.truth.json["states_rad"];
  ASSERT_EQ(m.states_rad.size(), states.size());
  EXPECT_NEAR(m.states_rad.back(), states.back().get<double>(), 0.05);
  fs::remove_all(rec.dir);
}

TEST(Detector, PlacesADoorsHingeOnItsAxisBehindThePanelNotWhereItsPlanesMeet) {
  // A door's face turns about an axis at the panel's back face, 18 mm behind it: its plane at
  // angle theta meets the closed one outside the panel, by 18 mm x tan(theta / 2). Measured
  // from there, doors were 1-1.4 cm too wide. Seed 37, sample 29 (hinge from twelve planes,
  // 2.1 cm too wide before) and sample 16 (hinge from the hinge search, 1.4 cm). Seed 17,
  // sample 0: seen from the right, the door turned past the camera's line of sight shows its
  // back, whose plane meets the closed face inside the panel (1 cm too narrow before; 2 cm
  // with the face's correction). Frames with seed 37's sample 29 open 56 degrees were estimated
  // closed (-0.04 rad): the cabinet's face behind the door outvoted the door's narrow panel.
  for (const auto& [seed, index] : {std::pair{37, 29}, std::pair{37, 16}, std::pair{17, 0}}) {
    const Detected d("door_axis", static_cast<std::uint64_t>(seed), index);
    ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << index << ": " << d.m.reason;
    ASSERT_TRUE(d.m.hinge_point_C && d.e.hinge_error_m) << index;
    EXPECT_LT(*d.e.hinge_error_m, 0.015) << index << ": " << describe(d.e);
    EXPECT_LT(d.e.width_error_m, 0.015) << index << ": " << describe(d.e);
    // The axis lies behind the face (towards the cabinet, +x_A), by about the board.
    const Eigen::Vector3d x_A = d.m.T_C_A.block<3, 1>(0, 0);
    const double behind = (*d.m.hinge_point_C - d.m.T_C_A.block<3, 1>(0, 3)).dot(x_A);
    EXPECT_GT(behind, 0.01) << index;
    EXPECT_LT(behind, 0.03) << index;
    // Single-frame state estimation measures the face's angle about that axis.
    const auto& states = d.rec.truth.json["states_rad"];
    for (std::size_t k = 0; k < states.size(); ++k) {
      if (states[k].get<double>() < 0.3) continue;
      const vision::StateEstimate s = vision::estimate_state(d.m, d.rec.seq, static_cast<int>(k));
      ASSERT_TRUE(s.valid) << index << " frame " << k << ": " << s.reason;
      EXPECT_NEAR(s.state, states[k].get<double>(), 0.03) << index << " frame " << k;
    }
  }
}

TEST(Detector, ReportsADoorsHingePointBesideItsFrontNotFarAlongTheAxis) {
  // Seed 37, sample 34: a door seen from above whose hinge came from its key plane and one
  // other state, its point 0.77 m along the axis from the door and the axis 3.4 degrees off:
  // there, the hinge lay 5.2 cm across the front from the true one. The model's hinge point is
  // the axis's point beside the front's centre.
  const Detected d("door_hinge_point", 37, 34);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  ASSERT_TRUE(d.m.hinge_point_C && d.m.hinge_axis_C && d.e.hinge_error_m);
  const Eigen::Vector3d a = d.m.hinge_axis_C->normalized();
  const Eigen::Vector3d centre = d.m.T_C_A.block<3, 1>(0, 3);
  EXPECT_LT(std::abs((centre - *d.m.hinge_point_C).dot(a)), 1e-6);
  EXPECT_LT(*d.e.hinge_error_m, 0.015) << describe(d.e);
  for (const auto& h : d.m.hypotheses) {
    if (h.cls != vision::ArticulationClass::kDoor || !h.hinge_point_C || !h.hinge_axis_C) continue;
    const Eigen::Vector3d c = h.T_C_A.block<3, 1>(0, 3);
    EXPECT_LT(std::abs((c - *h.hinge_point_C).dot(h.hinge_axis_C->normalized())), 1e-6);
  }
}

TEST(Detector, MeasuresTheFullWidthOfAnObliqueFrontWhoseFarSideTheArmPartlyHides) {
  // Seed 2026, sample 7: a front seen from the right, 49 degrees off its normal; in the open
  // frames part of its far side is missing, and the outermost of all its points gave a width
  // 5.7 cm short. The side's extent comes from the stretches of it that are in view.
  const Recorded rec = record_sample("oblique_arm", 2026, 7);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.01);
  EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.01);
  fs::remove_all(rec.dir);
}

TEST(Detector, TakesASidesEdgeWhereHalfTheClearFramesEndNotBetweenThemAndTheSpreadRest) {
  // Seed 31, sample 30: a drawer seen 45 degrees from the right; once fully out, its region
  // grew along a neighbour by 5 cm a frame in six of its twelve clear frames, and the median
  // of the side's extents fell 1 cm past the edge the other six agreed on (2 cm too wide in
  // all). Half the clear frames ending within 1 cm of each other are the edge.
  const Recorded rec = record_sample("side_cluster", 31, 30);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.008);
  EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.008);
  fs::remove_all(rec.dir);
}

TEST(Detector, CountsFramesWithNoDepthBeyondASideAsReachingAtLeastThatFar) {
  // Seed 3, sample 79: a drawer 0.80 m wide seen from the left. Its far side was clear in one
  // frame and without depth beyond it in two, all ending within 5 mm of each other; the arm
  // hid it in nine, and two clear frames of the open drawer ended 8 cm short: the median of
  // the three clear ones made it 7.8 cm too narrow. Seed 29, sample 107: one clear frame, 27
  // cm short of three early frames without depth beyond the side that showed all of it.
  // Frames without depth beyond a side show the front reaching at least that far.
  for (const auto& [seed, index] : {std::pair{3, 79}, std::pair{29, 107}}) {
    const Recorded rec =
        record_sample("side_faded_cluster", static_cast<std::uint64_t>(seed), index);
    const vision::DetectionResult m = detect_with_up(rec);
    ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << index << ": " << m.reason;
    EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.01) << index;
    EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.01) << index;
    fs::remove_all(rec.dir);
  }
}

TEST(Detector, MeasuresAnObliqueFrontWhoseFarSideLosesDepthAsItOpens) {
  // Seed 2026, sample 171: a front 0.59 m wide seen from 0.6 m, 57 degrees off its normal. Once
  // open, its far side meets the camera's rays beyond 72 degrees and returns no depth, so the
  // open frames show only half of it (0.37 m measured before). Frames with no depth just
  // beyond a side do not vote for that side's extent against frames that show it clear.
  const Recorded rec = record_sample("far_side_fades", 2026, 171);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.02);
  EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.02);
  EXPECT_LT(m.confidence, 0.5);  // seen 57 degrees off its normal
  fs::remove_all(rec.dir);
}

TEST(Detector, KeepsASlidingFrontADrawerWhenItsTrackPicksUpTurningPlanes) {
  // Seed 2026, sample 56: a single drawer seen from the front. Planes of the arm join the
  // front's track and make it look as if it turned; followed as a drawer, the front keeps its
  // whole face at one offset while open, so it is one.
  const Recorded rec = record_sample("track_turn", 2026, 56);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.02);
  const auto& states = rec.truth.json["states_m"];
  ASSERT_EQ(m.states_m.size(), states.size());
  double peak = 0.0;
  for (const auto& v : states) peak = std::max(peak, v.get<double>() - states[0].get<double>());
  EXPECT_NEAR(*std::max_element(m.states_m.begin(), m.states_m.end()), peak, 0.01);
  fs::remove_all(rec.dir);
}

TEST(Detector, DoesNotTakeSlicesOfATurningDoorForADrawer) {
  // Seed 2026, sample 158: a door seen from the front, opened by 66 degrees. Slices of its panel
  // at one offset look like a front sliding 0.59 m, in jumps of 0.29 m between two frames
  // (2.9 m/s, faster than a hand pulls a drawer); the door is the answer.
  const Recorded rec = record_sample("door_slices", 2026, 158);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << m.reason;
  const auto& states = rec.truth.json["states_rad"];
  ASSERT_EQ(m.states_rad.size(), states.size());
  EXPECT_NEAR(m.states_rad.back(), states.back().get<double>(), 0.05);
  fs::remove_all(rec.dir);
}

TEST(Detector, MeasuresADoorWhoseOpenFarEdgeIsHiddenFromItsClosedPanel) {
  // Seed 2026, sample 128: a door seen from the left, 40 degrees off its normal, opened by 59
  // degrees; the arm passes so close to the camera that it returns no depth, and it hides the
  // open panel's far part (its reach from the hinge was 14 cm short). Sample 111: a door 78 cm
  // wide whose open panel runs out of the image (28 cm short). Before it opens, each is a whole
  // panel in front of the cabinet's face: its reach comes from there. The arm's hand covers
  // sample 128's handle at the start; the handle is the patch under it.
  for (const int sample : {128, 111}) {
    const Recorded rec = record_sample("door_far_edge", 2026, sample);
    const vision::DetectionResult m = detect_with_up(rec);
    ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << sample << ": " << m.reason;
    EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.015) << sample;
    EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.015) << sample;
    ASSERT_TRUE(m.handle_C.has_value()) << sample;
    const vision::SampleErrors e = errors_of(rec, m);
    EXPECT_LT(e.handle_height_error_m, 0.01) << sample;
    EXPECT_LT(e.handle_depth_error_m, 0.01) << sample;
    EXPECT_TRUE(e.success) << sample;
    fs::remove_all(rec.dir);
  }
}

TEST(Detector, FindsADoorItsTracksCutApartBySearchingItsHinge) {
  // Seed 2026, sample 52: a door seen from below, opened by 52 degrees in a few frames; its
  // planes fell into tracks that moved in jumps or explained no hinge, so nothing was valid.
  // Searched for directly (the vertical line in the closed plane about which the frames' moved
  // points line up), the hinge makes it a door within the limits.
  const Recorded rec = record_sample("hinge_search", 2026, 52);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << m.reason;
  const vision::SampleErrors e = errors_of(rec, m);
  EXPECT_TRUE(e.success) << describe(e);
  fs::remove_all(rec.dir);
}

TEST(Detector, FollowsADoorThroughFramesThatShowItsPlaceOpenButNotItsPanel) {
  // Seed 2026, sample 1195, opened and closed again within 20 frames, seen from below at 0.67 m:
  // at its widest (60-67 degrees) the panel is edge-on at the image border, and the frames show
  // the face behind the door's place instead. Read as closed, those frames made the door jump
  // from 46 degrees to 0 and back ("something passing by"). Seeing behind the closed panel's
  // place, the door is open: its angle there is interpolated, and the door is measured.
  const Recorded rec = record_sample("door_out_of_view", 2026, 1195, true);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << m.reason;
  const vision::SampleErrors e = errors_of(rec, m);
  EXPECT_TRUE(e.success) << describe(e);
  // From frame 8 to 11 the door was open 53-67 degrees: no frame between the open ones reads it
  // closed.
  ASSERT_EQ(m.states_rad.size(), 20u);
  for (int k = 7; k <= 12; ++k) EXPECT_GT(m.states_rad[k], 0.3) << "frame " << k;
  fs::remove_all(rec.dir);
}

TEST(Detector, ReadsADoorJustShutAsClosedWhateverTheLeavingArmVotes) {
  // Seed 2026, sample 377, opened and closed again: once the door was shut, the leaving arm's
  // points in front of it voted for 28 degrees, the door seemed to stay open and "jump", and a
  // drawer hypothesis of the arm won with confidence 0.68-0.91 (a campaign trial protective-
  // stopped on it). Where most of the door's place shows the closed plane and nothing behind
  // it, the door is closed.
  const Recorded rec = record_sample("door_shut", 2026, 377, true);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << m.reason;
  ASSERT_EQ(m.states_rad.size(), 20u);
  for (int k = 15; k < 20; ++k) EXPECT_LT(m.states_rad[k], 0.05) << "frame " << k;
  const vision::SampleErrors e = errors_of(rec, m);
  EXPECT_TRUE(e.success) << describe(e);
  fs::remove_all(rec.dir);
}

TEST(Detector, MeasuresTheWholeDoorWhenTheArmCutsItsPlaneToAStrip) {
  // Seed 2026, samples 324 and 413, opened and closed again: the arm lies across the panel, so
  // each key frame showed a strip of it, 12-13 cm of a 28-31 cm door. The panel's points at
  // the door's angle beside the strip give its whole extent; the other strips, turning about
  // the same hinge with the same angles, are the same part, not rivals that make the door
  // doubtful.
  for (const int sample : {324, 413}) {
    const Recorded rec = record_sample("door_strips", 2026, sample, true);
    const vision::DetectionResult m = detect_with_up(rec);
    ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << sample << ": " << m.reason;
    const vision::SampleErrors e = errors_of(rec, m);
    EXPECT_LE(std::abs(e.height_error_m), 0.02) << sample;
    EXPECT_TRUE(e.success) << sample << ": " << describe(e);
    EXPECT_GE(m.confidence, 0.5) << sample;
    fs::remove_all(rec.dir);
  }
}

TEST(Detector, FindsTheClosedDoorInItsPlaceWhenTheOpenPanelCoversPixelsBesideIt) {
  // Seed 7, sample 48: a door seen 53 degrees off its normal. Its hinge, searched for, is
  // right, but the open panel's pixels saw the wall beside the door in the first frame, not the
  // closed door: "not one plane (not a closed front)". The closed door is where its place (the
  // rays through the closed panel) shows the closed plane in the first frame.
  const Recorded rec = record_sample("door_place", 7, 48);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << m.reason;
  const vision::SampleErrors e = errors_of(rec, m);
  EXPECT_TRUE(e.success) << describe(e);
  EXPECT_LT(m.confidence, 0.5);  // seen 53 degrees off its normal
  fs::remove_all(rec.dir);
}

TEST(Detector, TakesNoDoorWhoseHingeIsNeitherVerticalNorHorizontal) {
  // Seed 2026, sample 5: a drawer, and the demonstrator's arm beside it; planes of the arm met
  // the closed plane in lines 30-40 degrees from vertical and made door hypotheses that passed
  // every other check. Doors turn about vertical hinges, flaps about horizontal ones: such a
  // hinge is refused with its reason, and no door hypothesis left standing has one.
  const Recorded rec = record_sample("tilted_hinge", 2026, 5);
  const vision::DetectionResult m = detect_with_up(rec);
  EXPECT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  const Eigen::Vector3d up = up_in_camera(rec.seq, rec.truth);
  // The arm's door hypotheses are refused: for the hinge's tilt, or (rendered on some machines)
  // before that because the open panel starts far from the line the states share.
  int refused = 0;
  for (const auto& h : m.hypotheses) {
    if (h.verdict.find("from both vertical and horizontal") != std::string::npos ||
        h.verdict.find("from the line its states share: not a door") != std::string::npos) {
      ++refused;
    }
    const bool standing = h.verdict == "chosen" || h.verdict.rfind("lower score", 0) == 0;
    if (h.cls != vision::ArticulationClass::kDoor || !standing) continue;
    ASSERT_TRUE(h.hinge_axis_C.has_value());
    const double tilt = angle_deg(*h.hinge_axis_C, up);
    const double off = std::min({tilt, 180.0 - tilt, std::abs(90.0 - tilt)});
    EXPECT_LT(off, 15.0) << h.verdict;
  }
  EXPECT_GE(refused, 1);
  fs::remove_all(rec.dir);
}

TEST(Detector, TakesTheHandleOneClosedFrameShowedFreeOverThePatchJoinedToTheArm) {
  // Seed 11, sample 135: a door 80 x 25 cm seen from the left, 1.1 m away, its bar handle at
  // the right end under the arm in the reference and under the hand from frame 3. The first
  // patch 1-8 cm out of the front was the arm crossing that slab, 6 cm out: the handle came out
  // 2.6 cm deep and 1.4 cm low with confidence 0.66 (confident and wrong). That patch runs on
  // into cells standing out farther (the arm); frame 1 shows 7 cm of the bar standing free,
  // 2.8 cm nearer the front, which is the handle.
  const Detected d("handle_past_arm", 11, 135);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  ASSERT_TRUE(d.m.handle_C.has_value());
  EXPECT_LT(d.e.handle_depth_error_m, 0.01);
  EXPECT_LT(d.e.handle_height_error_m, 0.01);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, TakesTheHandleUnderTheHandThatCoversItAtTheStart) {
  // Seed 2026, sample 16: the demonstrator's hand is on the door's knob from the first frames,
  // so the reference shows hand and knob as one patch 2 cm too far out; the frames before the
  // grasp and after the release show the bare knob nearer the door.
  const Recorded rec = record_sample("hand_on_knob", 2026, 16);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << m.reason;
  ASSERT_TRUE(m.handle_C.has_value());
  const vision::SampleErrors e = errors_of(rec, m);
  EXPECT_LT(e.handle_depth_error_m, 0.01);
  EXPECT_LT(e.handle_height_error_m, 0.01);
  fs::remove_all(rec.dir);
}

TEST(Detector, IgnoresAnObjectPassingInFrontOfTheDrawer) {
  // Seed 2026, sample 159: a box passes between the camera and the drawer, its face parallel
  // to the front; the front is followed from its closed offset and within its footprint.
  const Recorded rec = record_sample("passing", 2026, 159);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  const auto& states = rec.truth.json["states_m"];
  ASSERT_EQ(m.states_m.size(), states.size());
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_NEAR(m.states_m[k], states[k].get<double>(), 0.015) << "frame " << k;
  }
  EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.02);
  EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.02);
  fs::remove_all(rec.dir);
}

TEST(Detector, BridgesAFrameWithoutDepth) {
  // A depth image that came back empty (a dropped frame) is not "the drawer closed".
  Recorded rec = record("dropped", "thesis_two_drawers", "cabinet/lower", 0.2, false);
  const std::size_t k = rec.seq.depth_m.size() - 3;
  std::fill(rec.seq.depth_m[k].begin(), rec.seq.depth_m[k].end(), std::nanf(""));
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  const auto& states = rec.truth.json["states_m"];
  ASSERT_EQ(m.states_m.size(), states.size());
  EXPECT_NEAR(m.states_m[k], states[k].get<double>(), 0.015);
  EXPECT_GT(m.confidence, 0.5);
  fs::remove_all(rec.dir);
}

namespace {

double handle_error(const vision::DetectionResult& m, const Truth& t) {
  if (!m.handle_C) return 1e9;
  const Eigen::Vector3d h(t.json["handle_C"][0], t.json["handle_C"][1], t.json["handle_C"][2]);
  return (*m.handle_C - h).norm();
}

}  // namespace

TEST(Detector, MeasuresADrawerWhoseFrontReturnsNoDepth) {
  // Seed 2026, sample 39: one dark drawer front (IR reflectivity 0.05) seen from the front at
  // 1.5 m. The sensor returns no depth on it at all: only its handle and the cabinet's face
  // around it. The outline is the hole, the axis the face's normal, the states the handle's.
  const Recorded rec = record_sample("dark_front", 2026, 39);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  EXPECT_NE(m.reason.find("without depth"), std::string::npos) << m.reason;
  EXPECT_GT(m.confidence, 0.5);
  EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.01);
  EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.01);
  const Eigen::Vector3d x_true = rec.truth.T_C_A.block<3, 1>(0, 0);
  EXPECT_LT(angle_deg(m.T_C_A.block<3, 1>(0, 0), x_true), 1.0);
  EXPECT_LT(handle_error(m, rec.truth), 0.01);
  const auto& states = rec.truth.json["states_m"];
  ASSERT_EQ(m.states_m.size(), states.size());
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_NEAR(m.states_m[k], states[k].get<double>() - states[0].get<double>(), 0.015)
        << "frame " << k;
  }
  ASSERT_FALSE(m.hypotheses.empty());
  EXPECT_EQ(m.hypotheses.front().verdict, "chosen");
  EXPECT_TRUE(m.front_without_depth);

  // Single-frame state estimation from the front's silhouette alone (the hand is on the handle
  // in the open frames).
  for (std::size_t k = 0; k < states.size(); k += 3) {
    const vision::StateEstimate e = vision::estimate_state(m, rec.seq, static_cast<int>(k));
    ASSERT_TRUE(e.valid) << e.reason;
    EXPECT_NEAR(e.state, states[k].get<double>() - states[0].get<double>(), 0.01) << "frame " << k;
    EXPECT_GT(e.confidence, 0.0);
  }
  // A front the camera almost touches shows no silhouette to fit: no answer, not a guess.
  {
    vision::DetectionResult touching = m;
    touching.T_C_A(2, 3) = 0.02;
    const vision::StateEstimate e = vision::estimate_state(touching, rec.seq, 0);
    EXPECT_FALSE(e.valid);
    EXPECT_NE(e.reason.find("silhouette"), std::string::npos) << e.reason;
  }
  // The model file keeps that it was a dark front, and refuses a nonsense board thickness.
  const fs::path model_path = rec.dir / "model.json";
  std::ofstream(model_path) << vision::model_to_json(m).dump();
  const vision::DetectionResult back = vision::read_model(model_path);
  EXPECT_TRUE(back.front_without_depth);
  EXPECT_DOUBLE_EQ(back.front_thickness_m, m.front_thickness_m);
  nlohmann::json bad = vision::model_to_json(m);
  bad["front_thickness_m"] = 0.5;
  std::ofstream(model_path) << bad.dump();
  try {
    vision::read_model(model_path);
    ADD_FAILURE() << "a 0.5 m thick front was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("front_thickness_m"), std::string::npos) << e.what();
  }
  fs::remove_all(rec.dir);
}

TEST(Detector, OutlinesADarkFrontFromEveryClosedFrameWhenTheArmHidesPartOfIt) {
  // Seed 2026, sample 65: a dark front seen from the left; the arm hangs over its left part at
  // the start and a passing box then hides the same part, so no single frame shows the whole
  // hole (from the first frames alone the width came out 9.5 cm short).
  const Recorded rec = record_sample("dark_hidden", 2026, 65);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.02);
  EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.02);
  fs::remove_all(rec.dir);
}

TEST(Detector, TakesTheDarkFrontsHandleOverTheArmInFrontOfIt) {
  // Seed 2026, sample 172: a dark drawer seen from the right. The lit path found only faces of
  // the arm, called them a door with confidence 0.95; they lie inside the dark front's outline,
  // whose handle slid straight out: a drawer.
  const Recorded rec = record_sample("dark_vs_arm", 2026, 172);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.02);
  // The dark front is the one chosen. Where the lit path chose a front (the arm's faces; on
  // some machines the renderer's output gives it none), that front lost to the dark outline
  // holding it.
  int chosen = 0;
  for (const auto& h : m.hypotheses) {
    if (h.verdict != "chosen") continue;
    ++chosen;
    EXPECT_TRUE(h.front_without_depth);
  }
  EXPECT_EQ(chosen, 1);
  fs::remove_all(rec.dir);
}

TEST(Detector, TakesTheDarkFrontOverTheArmInFrontOfItWhereTheArmHidItsOutline) {
  // Seed 11, sample 155: a dark drawer 67 x 34 cm seen from the left, 61 deg off its normal,
  // 1.3 m away. The upper arm, 50 cm in front of it, turned like a door (confidence 0.15) and
  // was chosen: its centre lies where the arm hid the dark front's outline in the reference,
  // so not inside that outline. Seen along its ray it lies inside the front's extent, 5 cm or
  // more in front of it: something in front of the dark front.
  const Detected d("dark_behind_arm", 11, 155);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.m.front_without_depth);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, TakesTheFaceTheDarkFrontsHandlesStandOutOfNotTheWallBehindTheCabinet) {
  // Seed 23, sample 192: three dark drawers filling a cabinet's face, seen from the left in low
  // light. Round the hole they leave, the wall is the largest plane, parallel to the face and
  // behind it; fitted to it, the handles stood 20 cm out, too far for handles, and nothing in
  // the hole moved ("unknown"). The face the handles stand 1-8 cm out of is the cabinet's.
  const Detected d("dark_face_not_wall", 23, 192);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.m.front_without_depth);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, TakesTheFaceTheHandlesStandOutOfWhereItHoldsAQuarterOfTheRim) {
  // Seed 17, sample 164: three dark drawers seen from the left in low light, the middle one
  // opened. The rim's first plane (33 % of its points) lies 23 deg off the face, and the face
  // holds 948 of the rim's 3171 points, just under the three tenths a first plane needs. Once
  // the rim is one face, another plane only chooses which: a quarter will do.
  const Detected d("dark_face_quarter", 17, 164);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.m.front_without_depth);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, KeepsTheLitDrawerWhereTheArmTooNearTheSensorLeftABrightHole) {
  // Seed 23, sample 151: a lit drawer seen from the left, the demonstrator's arm so near the
  // camera that it returns no depth. Weighed by the handles standing out of it, the cabinet's
  // face made that hole a dark front (the lit drawer's handle moving in it) and the dark answer
  // (0.26, 49 cm too tall) replaced the right one (1.00). The hole is as bright as its rim: no
  // dark front's.
  const Detected d("bright_hole_arm", 23, 151);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_FALSE(d.m.front_without_depth);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, FollowsADarkFrontsHandleBesideTheArmThatRunsOutOfTheImage) {
  // Seed 29, sample 79: a dark drawer seen from the left in low light, the demonstrator's arm
  // across it in the first frames. Its handle touched the arm, and through the arm the image
  // border, so it was no island of the hole and only the handles that never moved were
  // followed ("unknown"). The arm bounds the region too: the handle beside it is followed.
  const Detected d("dark_handle_beside_arm", 29, 79);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.m.front_without_depth);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, GripsTheLargestOfTheIslandsThatMovedWithADarkDrawer) {
  // Seed 31, sample 174: a small dark drawer seen from the left, near, in low light. A speck of
  // 3 cells followed out 4 mm farther than the 236-cell bar and was taken for the handle: the
  // grip was 3.2 cm too deep. Islands that travelled as far moved with one part; the largest
  // is its handle. (The front's width is 2.7 cm too large, so this sample still fails.)
  const Detected d("dark_speck_by_handle", 31, 174);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  ASSERT_TRUE(d.m.handle_C.has_value());
  EXPECT_LT(d.e.handle_depth_error_m, 0.01) << describe(d.e);
  EXPECT_LT(d.e.handle_height_error_m, 0.01) << describe(d.e);
}

TEST(Detector, TakesADarkDrawerWhoseBarFitsASidewaysShiftWhereTheHandCoversIt) {
  // Seed 13, sample 65: a dark drawer seen from the left in low light, its bar half under the
  // demonstrator's hand once open. The bar shifted along its own length lands on the stretch
  // left bare (53 of 57 points, against 25 straight out), so its track was "sideways, as about
  // a hinge" and the front's silhouette never weighed as a drawer's: a door (confidence 0.85,
  // wrong). A bar's sideways fit is doubtful; the drawer's silhouette explains the recording.
  const Detected d("dark_bar_sideways", 13, 65);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, TakesTheDarkDrawerOverALitFrontAskewOfTheFaceItSlidOutOf) {
  // Seed 3, sample 33: two dark drawers seen from the right, the upper one opened by 26 cm,
  // a box passing in front. The lit path took a plane of the arm that turned 15 deg for a
  // door with confidence 0.85 (confident and wrong), and the dark drawer whose handle slid
  // out along its face's normal lost to it ("a lit front elsewhere"). The lit "door" lies
  // 49 deg askew of the cabinet's face around the dark front: not a front of this cabinet.
  // Seed 3, sample 11: the side of the upper arm at the image's edge, 4 cm wide, slid 9 cm
  // "like a drawer" (confidence 1.0), 46 deg askew of the face.
  for (const int sample : {33, 11}) {
    const Detected d("askew_lit_" + std::to_string(sample), 3, sample);
    ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << sample << ": " << d.m.reason;
    EXPECT_TRUE(d.m.front_without_depth) << sample;
    EXPECT_TRUE(d.e.success) << sample << ": " << describe(d.e);
  }
}

TEST(Detector, DoubtsALitAnswerWhenADarkFrontElsewhereOpenedToo) {
  // Seed 11, sample 178: a lit drawer 72 cm wide, and a dark "door" elsewhere that the arm's
  // swing turned (82 deg). The lit drawer stays the answer, but one of the two is the arm, so
  // it is not a confident one.
  const Detected d("lit_and_dark", 11, 178);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_FALSE(d.m.front_without_depth);
  EXPECT_NE(d.m.reason.find("opened too"), std::string::npos) << d.m.reason;
  EXPECT_LT(d.m.confidence, 0.5);
}

TEST(Detector, TakesAnEdgeTheArmHidesForALowerBoundOfTheFrontsExtent) {
  // Seed 2026, sample 167: a drawer seen 45 deg from the left. Once it is open the arm stands
  // over its far side, where the arm had already been in the first frames, so it did not count
  // as "moved" and the side was taken as seen: 14 cm too narrow, with confidence 0.62.
  // Sample 197: seen 58 deg from the left; the arm crosses the far side while the drawer comes
  // out, and beyond it later there is no depth. Both kinds of frame bound the side from inside.
  for (const int sample : {167, 197}) {
    const Recorded rec = record_sample("hidden_edge", 2026, sample);
    const vision::DetectionResult m = detect_with_up(rec);
    ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << sample << ": " << m.reason;
    EXPECT_NEAR(m.width_m, rec.truth.json["width_m"].get<double>(), 0.02) << sample;
    EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.02) << sample;
    const vision::SampleErrors e = errors_of(rec, m);
    EXPECT_TRUE(e.success) << sample << ": " << describe(e);
    fs::remove_all(rec.dir);
  }
}

TEST(Detector, TakesNoSliverOfAHandleBesideTheArmForTheWholeHandle) {
  // Seed 2026, sample 134: a drawer seen from 0.8 m, 41 deg from the left, the arm across most
  // of the front from the first frame. Frame 0 shows only 6 cells of the handle's end beside it
  // (2 mm long); taken for the handle, its centre was 2.8 cm off along the opening axis with
  // confidence 0.76. A closed frame at the end shows the bar.
  const Recorded rec = record_sample("handle_sliver", 2026, 134);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  ASSERT_TRUE(m.handle_C.has_value());
  const vision::SampleErrors e = errors_of(rec, m);
  EXPECT_TRUE(e.handle_detected);
  EXPECT_LT(e.handle_depth_error_m, 0.01) << describe(e);
  EXPECT_LT(e.handle_height_error_m, 0.01) << describe(e);
  EXPECT_TRUE(e.success) << describe(e);
  fs::remove_all(rec.dir);
}

TEST(Detector, FollowsAFrontPastABoxNearItsLastOffset) {
  // Seed 11, sample 14: a drawer seen from above, closed again 9 cm between two frames while a
  // box is carried across it. A window of a fixed 8 cm about the front's last offset held the
  // box instead, and the front "jumped" back ("unknown"); the window now reaches on in the
  // direction the front was moving.
  const Detected d("box_at_last_offset", 11, 14);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
  const auto& truth = d.rec.truth.json["states_m"];
  ASSERT_EQ(d.m.states_m.size(), truth.size());
  for (std::size_t k = 0; k < truth.size(); ++k) {
    EXPECT_NEAR(d.m.states_m[k], truth[k].get<double>(), 0.02) << "frame " << k;
  }
}

TEST(Detector, TakesAFrontThatSlidesOutOfViewForADrawerWhenNoDoorExplainsIt) {
  // Seed 2026, sample 143: a drawer seen from 0.6 m, far to the right; as it opens, it leaves the
  // image and its far side loses depth, so while open it covers 59 % of its key region. Its
  // track picked up turning planes; no hinge explained them, and followed as a drawer it slid
  // 29 cm, steadily, its face at one offset. Half the key region is enough when the door was
  // refused (a piece of the drawer's box with confidence 0.4 was taken instead).
  const Detected d("slides_out_of_view", 2026, 143);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
  EXPECT_NEAR(d.m.width_m, d.rec.truth.json["width_m"].get<double>(), 0.02);
}

TEST(Detector, GripsAKnobAtItsEndFaceAndABarAboutItsAxis) {
  // A knob's standoff is measured to its end face, a bar's to its axis. Taken half a bar's
  // thickness behind its visible face, a knob came out 6-8 mm too deep on average; seed 11,
  // sample 11 (a knob seen from below, 1.2 m away) was 1.01 cm off with confidence 0.99.
  {
    const Detected d("knob_depth", 11, 11);
    ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
    ASSERT_TRUE(d.e.handle_detected);
    EXPECT_LT(d.e.handle_depth_error_m, 0.004) << describe(d.e);
    EXPECT_TRUE(d.e.success) << describe(d.e);
  }
  {
    // A bar (seed 2026, sample 134: 1.2 cm thick) stays gripped about its axis.
    const Detected d("bar_depth", 2026, 134);
    ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
    ASSERT_TRUE(d.e.handle_detected);
    EXPECT_LT(d.e.handle_depth_error_m, 0.004) << describe(d.e);
  }
}

TEST(Detector, MeasuresTheFrontWhereTheReferenceSawTheArmInFrontOfIt) {
  // Seed 11, sample 46: a drawer seen 49 deg from the left, the demonstrator's arm over its far
  // part in the first frame. There the open front never comes nearer than the reference (the
  // arm was nearer), so it is never "moved": the key region stops short and the footprint it
  // gives stopped the front's plane from growing on. The width was 2.5-5.8 cm short.
  const Detected d("front_behind_reference_arm", 11, 46);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
  EXPECT_NEAR(d.m.width_m, d.rec.truth.json["width_m"].get<double>(), 0.01);
}

TEST(Detector, KeysADrawerApartFromTheForearmHeldParallelToItsFront) {
  // Seed 2026, sample 181: a dark room, the drawer seen from 0.96 m, the demonstrator's forearm
  // held parallel to the front, 35 cm from the camera, in the first and the last frames. Linked
  // by orientation, the forearm's planes and the sliding front made one track, keyed on the
  // forearm's (the largest): "neither translated nor turned". The track's members 25-55 cm
  // farther than the forearm, keyed on their own, are the drawer.
  const Detected d("forearm_in_track", 2026, 181);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, FindsTheHingeOfADoorThatTurnsEdgeOnAfterThreeFrames) {
  // Seed 2026, sample 19: a door 41 x 17 cm seen from the right, 1.2 m away, opened by 43 deg.
  // Beyond 18 deg its panel is edge-on to the camera: its planes turned 11 deg over three
  // frames (too little for a door), and the hinge search took the arm reaching in before the
  // door moved for a panel at 45 deg ("unknown"). The search now follows the panel from closed,
  // 20 deg at most a frame, and the panel's extent along the hinge comes from the two open
  // frames where the closed door in the reference ends with them (the key frame's plane ran
  // 10 cm on into the drawer below).
  const Detected d("edge_on_door", 2026, 19);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, PlacesADoorsHingeWhereTheLinesOfItsStatesMeet) {
  // Seed 2026, sample 31: a door 41 x 33 cm seen from the left, opened by 35 deg, its panel
  // followed in three frames at 4-14 deg. Binned by angle, a line 5 cm beyond the hinge scored
  // as well as the hinge (the panel's points near the hinge barely move), and the door came
  // out 2.4 cm too wide with confidence 0.96. Each frame's panel, fitted by a line of its own,
  // crosses the closed plane at the hinge.
  const Detected d("hinge_from_lines", 2026, 31);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
  EXPECT_LT(d.e.width_error_m, 0.015);
}

TEST(Detector, PlacesTheHingeOfADoorTurningAwayBeyondWhatItsTurnShowedOfTheInside) {
  // Seed 2026, sample 190: a door 50 x 34 cm seen from the left, 50 deg off its normal, its
  // hinge on the right: opened by 35 deg it turns away from the camera and is edge-on from
  // about 20 deg. Binned by angle, the arm and the cabinet's inside scored best about a line
  // 19 cm inside the door (33 cm wide, hinge 17 cm off). Frame 7's panel line crossed the plane
  // at the hinge but more than 10 cm from that line, and was not taken. Of the cells where the
  // face later showed the inside (the door's place), 626 of 1404 lay past the line scored
  // best, none past the crossing: the crossing is the hinge.
  const Detected d("turned_away", 2026, 190);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
  ASSERT_TRUE(d.e.hinge_error_m.has_value());
  EXPECT_LT(*d.e.hinge_error_m, 0.02);
}

TEST(Detector, KeysADoorFromTheHingeSearchWhereItsPanelReachesTheHinge) {
  // Seed 11, sample 63: a door seen from the left, opened by 49 deg, edge-on to the camera
  // from about 25 deg, the upper arm held upright beside its free edge. In the frame of most
  // support the "panel" at 45 deg was the upper arm, starting 38 cm from the hinge (refused);
  // the key frame is now the best-supported one whose cells run in to near the hinge. Its
  // line, an arc at most half of whose points lie within 5 mm of one line, also no longer
  // pulls the hinge 3.4 cm off the lines of the panel's states.
  const Detected d("arm_beside_edge", 11, 63);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
  ASSERT_TRUE(d.e.hinge_error_m.has_value());
  EXPECT_LT(*d.e.hinge_error_m, 0.02);
}

TEST(Detector, KeepsTheClosedPlaneADoorTurnedFromWhenKeyedAgainAtItsOpenFrame) {
  // Seed 2026, sample 53: a door 83 cm wide seen from the right, 1.7 m away, opened by 63 deg.
  // Its track's key plane fell short of the hinge, so the door was evaluated again from the
  // frame of its largest angle; behind the open panel's cells there the reference shows the
  // wall beside the cabinet, which became the "closed plane": the front's normal 33 deg off.
  // The door turned from the closed plane found first, and keeps it.
  const Detected d("rekey_closed", 2026, 53);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_LT(d.e.axis_error_deg, 3.0);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, TakesADoorsSideWhereTheClosedDoorAndTheOpenPanelInTwoFramesAgree) {
  // Seed 13, sample 70: a door 63 x 21 cm seen close up from the left, opened by 52 deg and
  // shut again. The arm across the key frame's panel cut its band along the hinge to 16 cm;
  // the closed door in the reference runs 4.7 cm past it (too far for the few centimetres a
  // grazing view loses), so the door came out 4.6 cm short with confidence 0.97 (confident and
  // wrong). Four open frames show the panel reach that same side within 1 cm: a neighbour
  // joined to the closed door would not turn with the panel.
  const Detected d("closed_and_open_agree", 13, 70);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_NEAR(d.m.height_m, d.rec.truth.json["height_m"].get<double>(), 0.01);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, EndsADoorsHeightWhereTheClosedDoorAndMostOpenFramesEndIt) {
  // Seed 17, sample 113: a wide, low door (84 x 23 cm) seen from below, opened by 64 deg. The
  // key frame's panel ran on 5 cm past the door's lower edge, and the answer was 28 cm high
  // with confidence 0.96 (confident and wrong). The closed door in the reference ends 5 cm
  // short of the key band, where six of the nine open frames end the panel too (within 1 cm).
  const Detected d("most_frames_end_it", 17, 113);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_NEAR(d.m.height_m, d.rec.truth.json["height_m"].get<double>(), 0.01);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, GripsAKnobSeenFromTheSideAtItsEndFace) {
  // Seed 23, sample 24: a door with a 3 cm knob, seen from the right 42 deg off its normal. The
  // pixels mixed between the knob's far edge and the door behind it run on across the door
  // along the rays, so the knob's patch was 5.6 cm across, taken for a bar and gripped 8 mm
  // behind its face: the handle's depth came out 1.03 cm off with confidence 0.74 (confident
  // and wrong). Its face, the points within 1 cm of the outermost, is 3 cm across: a knob.
  const Detected d("knob_from_the_side", 23, 24);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_LT(d.e.handle_depth_error_m, 0.005) << describe(d.e);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, TakesNoDrawerForABoxCarriedAcrossTheView) {
  // Seed 23, sample 16: a dark door (no depth) seen from in front, opened by 47 deg while a
  // box is carried across in front of it, 5 cm across and 8 mm nearer in each frame.
  // The box's face was the only moving plane with depth, and was taken for a drawer pulled out
  // 6.4 cm with confidence 0.96 (confident and wrong). Its full extent moved 31 cm across its
  // own face over the frames: a drawer's front keeps its place across its face.
  const Detected d("box_carried_past", 23, 16);
  EXPECT_NE(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_FALSE(d.e.confident_wrong) << describe(d.e);
  bool said = false;
  for (const auto& h : d.m.hypotheses) {
    said = said || h.verdict.find("across its own face") != std::string::npos;
  }
  EXPECT_TRUE(said) << d.m.reason;
}

TEST(Detector, IsNeverConfidentOfADrawerWhoseSideWasHiddenInEveryFrame) {
  // Seed 23, sample 130: a drawer seen from the left, the demonstrator's arm in front of its
  // left side when closed and the side out of the image once open: its width is a lower bound
  // (7.3 cm short), and the answer had confidence 0.6 (confident and wrong).
  const Detected d("side_hidden", 23, 130);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_NE(d.m.reason.find("lower bound"), std::string::npos) << d.m.reason;
  EXPECT_LT(d.m.confidence, 0.5);
}

TEST(Detector, IsNeverConfidentOfAHandlePlacedWhereTheHandHeldIt) {
  // Seed 31, sample 117: a wide drawer seen from the left, its bar under the demonstrator's arm
  // or hand in every frame that showed it closed. The handle is placed where the hand was, 5 cm
  // below the bar, and the answer had confidence 0.50 (confident and wrong).
  const Detected d("hand_placed_handle", 31, 117);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_NE(d.m.reason.find("its place is the hand's"), std::string::npos) << d.m.reason;
  EXPECT_LT(d.m.confidence, 0.5);
}

TEST(Detector, FollowsAFrontPushedShutUntilItIsClosedWhateverPassesAfterwards) {
  // Seed 3, sample 18: a drawer seen from in front, pushed shut at 6 cm a frame; its last
  // centimetres no longer count as moved, so the track lost it 4.6 cm from closed. Two frames
  // later a box carried across the view, 34 cm in front of the face, was inside the widened
  // window and the front "jumped" there ("unknown"). Pushed shut as fast as it was going, it is
  // closed by then: it is looked for about its closed offset, and held closed where it is lost.
  const Detected d("pushed_shut", 3, 18);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
  const auto& truth = d.rec.truth.json["states_m"];
  ASSERT_EQ(d.m.states_m.size(), truth.size());
  for (std::size_t k = 15; k < truth.size(); ++k) {
    EXPECT_NEAR(d.m.states_m[k], truth[k].get<double>(), 0.02) << "frame " << k;
  }
}

TEST(Detector, TakesTheBarBehindTheFingersWhereTheyOverlapAcrossTheFront) {
  // Seed 17, sample 193: a drawer seen from the left, the hand on its handle in the key frame:
  // a few fingers, 7 cells 5.9 cm out of the front, were the first patch found, and the
  // handle's depth came out 2.2 cm off with confidence 0.91 (confident and wrong). The bare bar
  // (13.7 cm long, 3.7 cm out) in two closed frames lies 8 cm across from the fingers' centre:
  // the two overlap across the front, so it is the handle behind them.
  const Detected d("fingers_on_bar", 17, 193);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_LT(d.e.handle_depth_error_m, 0.01) << describe(d.e);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, TakesNoGreySeamWithinAFewCentimetresOfADarkFrontsEdge) {
  // Seed 17, sample 152: a dark drawer (no depth) 81 cm wide, seen from in front in low light.
  // The grey of its closed frames darkens 3.2 cm inside its right edge, and that was taken for
  // the seam to a neighbour: 3.1 cm short with confidence 0.85 (confident and wrong). No front
  // is that narrow; a grey seam must leave 5 cm of the outline beyond it.
  const Detected d("seam_near_edge", 17, 152);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_NEAR(d.m.width_m, d.rec.truth.json["width_m"].get<double>(), 0.015);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, TakesADarkDrawerWhoseHandleOneFrameFitsShiftedSidewaysUnderTheHand) {
  // Seed 17, sample 17: a dark drawer (no depth) seen from below in low light, pulled out
  // 20 cm. In one open frame the fingers hid all but 22 of its handle's 115 points, and those
  // fit a sideways shift better than a straight one: the handle was said to swing "as about a
  // hinge" and the drawer was refused ("unknown"). A door's handle swings sideways in every
  // frame well open; one frame is not enough.
  const Detected d("one_frame_sideways", 17, 17);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, TakesNoDrawerForADarkDoorWhoseSilhouetteADrawerDoesNotExplain) {
  // Seed 3, sample 0: a dark door (no depth) seen from the right in low light, opened by 52 deg
  // and shut again. Followed straight out, its handle is found in two frames well open, and
  // fits a sideways shift clearly better in one of them. That one frame does not make it a
  // door's (the hand may fit it), but a drawer pulled out explains only 7 % of what the closed
  // front does not in the open frames: no drawer is taken (it was once, with confidence 0.82).
  const Detected d("one_sideways_door", 3, 0);
  EXPECT_NE(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_FALSE(d.e.confident_wrong) << describe(d.e);
}

TEST(Detector, FollowsADarkDoorsHandleAtItsFreeEdgeThatTouchesTheHolesRim) {
  // Seed 17, sample 121: three stacked dark fronts seen from in front in low light; the middle
  // one is a door whose handle runs to its free edge, so in the depth image it touches the
  // cabinet around the hole and is no island in it: only the other fronts' handles, which did
  // not move, were followed ("unknown: nothing opened there"). A patch standing out of the
  // face, a handle's size, touching the hole is a handle too; followed straight out it is lost
  // once it swings sideways, but it moved out 45 cm first, which makes it the part's handle over
  // the ones that never moved, and the door's silhouette decides.
  const Detected d("handle_at_rim", 17, 121);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, BoundsADarkDoorByWhatItRevealedWhereItsHoleRunsOutOfTheImage) {
  // Seed 11, sample 93: a dark door 46 x 34 cm seen from below in low light, opened by 60 deg.
  // Its handle, at the rim of the hole it leaves in the depth image, is followed now, and the
  // silhouettes say a door hinged at its right; but the hole runs on out of the image below
  // it, and the outline made it 60 cm high. What its turn revealed of the cabinet's face bounds
  // it instead.
  const Detected d("hole_out_of_image", 11, 93);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_NEAR(d.m.height_m, d.rec.truth.json["height_m"].get<double>(), 0.02);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, KeepsALitDrawerWhoseHandleTouchesTheHoleTheArmLeavesNearTheSensor) {
  // Seed 3, sample 59: a lit drawer seen from the left in low light; the arm passing too near
  // the sensor leaves a hole in most of the first frames, and the drawer's handle touches it.
  // The hole has depth in the first frame (it is no dark front's), so no handle at its rim is
  // followed there, and the lit drawer (confidence 0.99) is not replaced by a "dark front"
  // 20 cm wide (it was, for a while, while writing the handles at the rim).
  const Detected d("arm_hole_beside_handle", 3, 59);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, LeavesTheHandOnADoorsEdgeOutOfItsHeight) {
  // Seed 11, sample 6: a door 26 cm high seen from above, opened by 52 deg, the hand along its
  // far edge running 9 cm past its end in the frames of its largest angle. Keyed on one of
  // those frames, the panel's extent along the hinge took the hand in (35 cm). Inside the key
  // band a sparse bin whose points lie at one distance from the hinge is not the panel.
  const Detected d("hand_on_edge", 11, 6);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_NEAR(d.m.height_m, d.rec.truth.json["height_m"].get<double>(), 0.02);
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, KeepsTheThinlySeenTopOfADoorsPanelInItsHeight) {
  // Seed 7, sample 48: a door seen 53 deg off its normal, opened by 52 deg; in its last frames
  // the panel's upper half shows as a few points per band along the hinge, at one distance
  // from it. Those bins are sparse against the panel's own (dense), not the hand: the height
  // stays 28.5 cm.
  const Detected d("thin_top", 7, 48);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_NEAR(d.m.height_m, d.rec.truth.json["height_m"].get<double>(), 0.02);
}

TEST(Detector, TakesNoPartThatFollowedFrameByFrameNeverOpenedAsFarAsAPartMust) {
  // Seed 5, sample 75: a door 71 x 32 cm seen from the right, opened by 45 deg over the dark
  // background beside the cabinet. A track of the arm's faces turned 14 deg between its
  // members, but followed frame by frame its "door" stayed at 0 in every frame (score 0): it
  // was still valid, chosen with confidence 0.5 (the hinge 34 cm off), and no other candidate
  // was searched for its hinge. A part that never left its closed state is not the part that
  // opened; the hinge search then finds the door.
  {
    const Detected d("never_opened_door", 5, 75);
    ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
    EXPECT_TRUE(d.e.success) << describe(d.e);
  }
  // Seed 5, sample 21: a dark drawer 80 cm wide seen from the right; such a "door" of the
  // arm's (states all 0) was chosen over it.
  {
    const Detected d("never_opened_vs_dark", 5, 21);
    ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
    EXPECT_TRUE(d.e.success) << describe(d.e);
  }
  // Seed 11, sample 187: a door 48 x 24 cm seen from the right, opened by 52 deg and turning
  // away from the camera. Its track put the hinge at the free edge and followed it to 5 deg
  // while its place showed the inside (confidence 0): less than a door must open. Refused, the
  // hinge search finds the hinge on the other side.
  {
    const Detected d("short_turn", 11, 187);
    ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
    EXPECT_TRUE(d.e.success) << describe(d.e);
  }
}

TEST(Detector, DoubtsADoorWhoseTurnAccountsForLittleOfWhatMoved) {
  // Seed 11, sample 1: a dark door (no depth) opened by 56 deg, the arm bent at the elbow in
  // front of the wall beside it. The hinge search, taking doors that account for 5 % of the
  // moved points (edge-on panels), took the forearm swinging about the upper arm for a door
  // with confidence 1.0. Its turn accounts for 15 % of what moved: confidence falls with that
  // share below 30 %, and the operator is asked for another recording.
  const Detected d("arm_as_door", 11, 1);
  if (!d.e.success) {
    EXPECT_LT(d.m.confidence, 0.5) << d.m.reason;
  }
}

TEST(Detector, ClosesADrawerSeenFromBelowOntoThePlaneParallelToItsOpenFront) {
  // Seed 11, sample 161: a drawer seen from below, 1.2 m away. Opened by 27 cm, its front
  // covers mostly the wall beyond the closed front in the first frame; a plane fitted freely to
  // the few points of the closed front tilted 25 deg towards the wall, and the wall, 80 cm
  // behind, was taken for the closed state: the front "jumped" 0.9 m ("unknown"). The closed
  // front is the nearest slab of points parallel to the open one.
  const Recorded rec = record_sample("closed_parallel", 11, 161);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  const vision::SampleErrors e = errors_of(rec, m);
  EXPECT_TRUE(e.success) << describe(e);
  ASSERT_TRUE(e.state_error.has_value());
  EXPECT_LT(*e.state_error, 0.01);
  fs::remove_all(rec.dir);
}

TEST(Detector, TurnsADarkDoorsSilhouetteAboutTheHingeAtOneSideOfItsOutline) {
  // Seed 2026, sample 10: a dark door seen from below. Its handle first slides out along the
  // face's normal, then swings away sideways and is lost: not a drawer (an earlier version took
  // it for one with confidence 0.85; the next said "unknown"). The panel returns no depth, but
  // its silhouette does: turned about a hinge at the left or the right side of the hole it
  // leaves (on the cabinet's face), it must hide no depth behind it and leave no dark pixel
  // where the scene or the cabinet's face behind the closed door shows. One side explains the
  // frames, the other and a drawer pulled out do not.
  const Recorded rec = record_sample("dark_door", 2026, 10);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << m.reason;
  EXPECT_TRUE(m.front_without_depth);
  EXPECT_NE(m.reason.find("turned about a hinge"), std::string::npos) << m.reason;
  const vision::SampleErrors e = errors_of(rec, m);
  EXPECT_TRUE(e.success) << describe(e);
  ASSERT_TRUE(m.hinge_point_C && m.hinge_axis_C);
  const auto vec = [&](const char* key) {
    return Eigen::Vector3d(rec.truth.json[key][0], rec.truth.json[key][1], rec.truth.json[key][2]);
  };
  // The hinge line: along the true one (the truth's axis is the door's up, whichever way it
  // opens) and through the true hinge within 1.5 cm; a positive turn about the axis opens the
  // door towards the camera.
  const Eigen::Vector3d axis = vec("hinge_axis_C"), point = vec("hinge_point_C");
  const double tilt = angle_deg(*m.hinge_axis_C, axis);
  EXPECT_LT(std::min(tilt, 180.0 - tilt), 5.0);
  const Eigen::Vector3d off = *m.hinge_point_C - point;
  EXPECT_LT((off - axis * axis.dot(off)).norm(), 0.015);
  const Eigen::Vector3d x = m.T_C_A.block<3, 1>(0, 0), c = m.T_C_A.block<3, 1>(0, 3);
  const Eigen::Vector3d to_free_edge = c - *m.hinge_point_C;
  EXPECT_LT(m.hinge_axis_C->cross(to_free_edge).dot(x), 0.0) << "a positive turn opens it";
  // The angle in every frame (the panel stays in the image here: 60 degrees).
  const auto& truth = rec.truth.json["states_rad"];
  ASSERT_EQ(m.states_rad.size(), truth.size());
  ASSERT_TRUE(e.state_error.has_value());
  EXPECT_LT(*e.state_error, 0.02);  // median, rad
  const double seen = *std::max_element(m.states_rad.begin(), m.states_rad.end());
  double true_max = 0.0;
  for (const auto& v : truth) true_max = std::max(true_max, v.get<double>());
  EXPECT_NEAR(seen, true_max, 0.05);
  // One frame does not measure it (the points near it are the cabinet's face behind it and its
  // surroundings): no estimate, saying why, so that a trial uses the robot's angle instead.
  const vision::StateEstimate one = vision::estimate_state(m, rec.seq, 12);
  EXPECT_FALSE(one.valid);
  EXPECT_NE(one.reason.find("dark door"), std::string::npos) << one.reason;
  fs::remove_all(rec.dir);
}

TEST(Detector, SplitsStackedDarkFrontsAtTheLitGapBetweenThem) {
  // Seed 11, sample 23: two stacked dark fronts seen from in front leave one hole in the depth
  // image, holding both handles. The gap between them is no darker line (the seams of lit
  // fronts): it shows the lit cabinet behind them, bright in the colour image and, where the
  // sensor returns it, with depth behind the fronts' face. It bounds the open drawer (an
  // earlier version said "unknown": its outline could not be told from the other's).
  const Recorded rec = record_sample("dark_lit_gap", 11, 23);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << m.reason;
  EXPECT_TRUE(m.front_without_depth);
  const vision::SampleErrors e = errors_of(rec, m);
  EXPECT_TRUE(e.success) << describe(e);
  EXPECT_NEAR(m.height_m, rec.truth.json["height_m"].get<double>(), 0.02);
  fs::remove_all(rec.dir);
}

TEST(Detector, SaysUnknownForDarkFrontsItCannotSeparate) {
  // Seed 2026, sample 93: two stacked dark fronts whose gap the sensor does not resolve: one
  // hole holding both handles. Without the colour image, which part of it is the open drawer is
  // not guessed.
  {
    Recorded rec = record_sample("dark_merged", 2026, 93);
    rec.seq.read_grey = nullptr;
    const vision::DetectionResult m = detect_with_up(rec);
    EXPECT_EQ(m.cls, vision::ArticulationClass::kUnknown) << m.reason;
    EXPECT_NE(m.reason.find("shares its dark region"), std::string::npos) << m.reason;
    // A colour image missing from the recording, read when the dark front needs it, is an
    // error naming it.
    rec.seq = vision::load_depth_sequence(rec.dir);
    const fs::path colour0 = rec.dir / "color" / "000000.png";
    ASSERT_TRUE(fs::remove(colour0));
    try {
      detect_with_up(rec);
      ADD_FAILURE() << "detection went on without the colour image";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(colour0.string()), std::string::npos) << e.what();
    }
    fs::remove_all(rec.dir);
  }
}

TEST(Detector, SeparatesStackedDarkFrontsByTheGapsBetweenThemInColour) {
  // Stacked dark fronts leave one hole in the depth image; the 5 mm gaps between them show
  // only in colour, as lines a little darker than the fronts. Seed 2026, sample 93: both
  // handles in the hole (it was "unknown"); 151, recorded as a campaign does (closed again):
  // the upper front's handle out of view, and the hole, running out of the image, made the
  // drawer 12 cm too tall and doubted; 321: low light, the gap only 0.7 grey levels darker, and
  // the arm's edges crossing the front in the closed frames.
  for (const auto& [sample, closed_again] :
       {std::pair{93, false}, std::pair{151, true}, std::pair{321, true}}) {
    const Recorded rec = record_sample("dark_stacked", 2026, sample, closed_again);
    const vision::DetectionResult m = detect_with_up(rec);
    ASSERT_EQ(m.cls, vision::ArticulationClass::kDrawer) << "sample " << sample << ": " << m.reason;
    EXPECT_TRUE(m.front_without_depth) << "sample " << sample;
    const vision::SampleErrors e = errors_of(rec, m);
    EXPECT_LT(std::abs(e.height_error_m), 0.01) << "sample " << sample << ": " << describe(e);
    EXPECT_LT(std::abs(e.width_error_m), 0.02) << "sample " << sample << ": " << describe(e);
    EXPECT_LT(std::abs(e.handle_height_error_m), 0.01)
        << "sample " << sample << ": " << describe(e);
    EXPECT_EQ(m.reason.find("runs out of the image"), std::string::npos)
        << "sample " << sample << ": " << m.reason;
    EXPECT_TRUE(std::find(m.dark_neighbours.begin(), m.dark_neighbours.end(), true) !=
                m.dark_neighbours.end())
        << "sample " << sample;
    if (sample == 151) {
      // The upper front lies past the gap above (+z). Dark there says nothing about this
      // front's opening: counted, it pulled single-frame estimates 8-18 cm too far open (the
      // campaign's "verify open" failed on it). Each estimate is right or not given.
      EXPECT_TRUE(m.dark_neighbours[3]);
      const auto& states = rec.truth.json["states_m"];
      int answered = 0;
      for (std::size_t k = 0; k < states.size(); k += 2) {
        const vision::StateEstimate est = vision::estimate_state(m, rec.seq, static_cast<int>(k));
        if (!est.valid) continue;
        ++answered;
        EXPECT_NEAR(est.state, states[k].get<double>() - states[0].get<double>(), 0.015)
            << "frame " << k;
      }
      EXPECT_GT(answered, 3);
      // The model file keeps the sides, and names a side it does not know.
      const fs::path model_path = rec.dir / "model.json";
      std::ofstream(model_path) << vision::model_to_json(m).dump();
      EXPECT_EQ(vision::read_model(model_path).dark_neighbours, m.dark_neighbours);
      nlohmann::json bad = vision::model_to_json(m);
      bad["dark_neighbour_sides"] = {"+z", "up"};
      std::ofstream(model_path) << bad.dump();
      try {
        vision::read_model(model_path);
        ADD_FAILURE() << "a side 'up' was accepted";
      } catch (const InputError& err) {
        EXPECT_NE(std::string(err.what()).find("dark_neighbour_sides[1]"), std::string::npos)
            << err.what();
      }
    }
    fs::remove_all(rec.dir);
  }
}

TEST(Detector, PlacesADarkDrawersSideTowardsItsNeighbourWhereItsPulledOutSilhouetteFits) {
  // Seed 2026, sample 152: three stacked dark fronts in low light, seen from below; one hole
  // holds the open drawer's handle and the middle front's, and the gap between them does not
  // show in colour (it was "unknown": its outline could not be told from the other's). The
  // side between the two handles is where the front pulled out to its handle's state explains
  // the open frames best; said, and doubted, since no gap was seen.
  const Detected d("dark_motion_split", 2026, 152);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.m.front_without_depth);
  EXPECT_TRUE(d.e.success) << describe(d.e);
  EXPECT_LT(std::abs(d.e.height_error_m), 0.01) << describe(d.e);
  EXPECT_NE(d.m.reason.find("no gap showed"), std::string::npos) << d.m.reason;
  EXPECT_LT(d.m.confidence, 0.5);
  EXPECT_TRUE(std::find(d.m.dark_neighbours.begin(), d.m.dark_neighbours.end(), true) !=
              d.m.dark_neighbours.end());
}

TEST(Detector, NeverSizesADarkFrontByAHoleThatRunsOnIntoTheBackground) {
  // Seed 2026, sample 195: two stacked dark fronts seen from the right, beside a background
  // that returns no depth either: that hole runs on into it (1.27 m wide). A side placed between
  // the handles by the drawer's motion would leave the others the hole's, and the model 83 cm
  // too wide (it came out so with confidence 0.04); the answer was "unknown". The fronts' own
  // hole, whose face is now the plane their handles stand out of (not the cabinet's side),
  // gives the drawer its size.
  const Detected d("dark_split_background", 2026, 195);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.m.front_without_depth);
  EXPECT_TRUE(d.e.success) << describe(d.e);
  EXPECT_NEAR(d.m.width_m, d.rec.truth.json["width_m"].get<double>(), 0.02);
}

TEST(Detector, OutlinesTheDarkFrontAroundItsHandleWhereAGapWithDepthSplitsTheHole) {
  // Seed 11, samples 101 and 134: stacked dark fronts seen from in front, the lower one opened.
  // In the closed frames the gap between them shows the cabinet behind (depth behind the face)
  // along its length, so the outline taken again from those frames falls in two parts; the
  // larger (the upper front) was taken, the moving handle lay outside it, and the upper front's
  // handle inside made it "unknown". The front is the part around the moving handle.
  for (const int sample : {101, 134}) {
    const Detected d("dark_gap_depth", 11, sample);
    ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer)
        << "sample " << sample << ": " << d.m.reason;
    EXPECT_TRUE(d.m.front_without_depth) << "sample " << sample;
    EXPECT_TRUE(d.e.success) << "sample " << sample << ": " << describe(d.e);
    EXPECT_LT(std::abs(d.e.height_error_m), 0.01) << "sample " << sample << ": " << describe(d.e);
  }
}

TEST(Detector, FollowsADarkDrawersHandleThatTheHandHidWhileItWasPulled) {
  // Seed 11, sample 197: two stacked dark fronts in low light, seen from the left. The hand
  // covers the lower drawer's handle from the third frame until it lets go, 0.275 m out, two
  // frames before the end: lost in most frames, it lost to the upper front's handle, which was
  // followed in all and had not moved ("nothing opened there"). Found closed at the start and
  // out at one travel in two frames running, it is the drawer's.
  const Detected d("dark_hidden_handle", 11, 197);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
  EXPECT_TRUE(d.m.front_without_depth);
  EXPECT_TRUE(d.e.success) << describe(d.e);
  ASSERT_EQ(d.m.states_m.size(), 20U);
  EXPECT_NEAR(d.m.states_m.back(), d.rec.truth.json["states_m"].back().get<double>(), 0.01);
}

TEST(Detector, BoundsADarkDoorByWhatItsTurnRevealedOfTheCabinetsFace) {
  // Dark doors whose handle does not move as a drawer's, or whose hole is no outline: once the
  // panel turns away, the cabinet's face shows where it stood. That patch spans the door's
  // height and runs in from its free edge; the hinge is where the turning silhouette fits best.
  // Seed 2026, sample 75: the lowest of three stacked dark fronts, seen from below (its handle,
  // at the front's edge, swings out of the hole; the handles left in it did not move); seed 11,
  // sample 93: no handle inside the hole; seed 2026, sample 2: the hole runs into a background
  // that returns no depth either (10 x 4 m). Each was "unknown". Since session 20 the handle at
  // the rim of sample 75's hole is followed, and the door's silhouettes about its outline decide
  // it (the outline is not cut by the image there); the other two are still bounded by what
  // the turn revealed.
  for (const auto& [seed, sample] :
       {std::pair<std::uint64_t, int>{2026, 75}, {11, 93}, {2026, 2}}) {
    const Detected d("dark_revealed_door", seed, sample);
    ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor)
        << "sample " << sample << ": " << d.m.reason;
    EXPECT_TRUE(d.m.front_without_depth) << "sample " << sample;
    EXPECT_TRUE(d.e.success) << "sample " << sample << ": " << describe(d.e);
    if (sample != 75) {
      EXPECT_NE(d.m.reason.find("revealed of the cabinet's face"), std::string::npos) << d.m.reason;
    }
    // Its hinge side was placed, not seen: doubted.
    EXPECT_LT(d.m.confidence, 0.5) << "sample " << sample;
    ASSERT_TRUE(d.m.handle_C.has_value()) << "sample " << sample;
    EXPECT_LT(std::abs(d.e.handle_height_error_m), 0.01) << "sample " << sample;
  }
}

TEST(Detector, TakesADoorsSizeFromItsClosedPanelWhenTheOpenPanelRunsOutOfTheImage) {
  // Seed 2026, sample 390, recorded as a campaign does: the open panel swings out of the image,
  // but in the reference the closed door shows whole, clear of the border, and its reach and
  // extent along the hinge are the measured ones. The size is measured, not a lower bound (it
  // was doubted to confidence 0.19, and the campaign trial refused).
  const Recorded rec = record_sample("door_cut_open", 2026, 390, true);
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << m.reason;
  const vision::SampleErrors e = errors_of(rec, m);
  EXPECT_TRUE(e.success) << describe(e);
  EXPECT_EQ(m.reason.find("runs out of the image"), std::string::npos) << m.reason;
  EXPECT_GT(m.confidence, 0.5) << m.reason;
  fs::remove_all(rec.dir);
}

TEST(Detector, TakesADoorWhoseTrackFollowedAsADrawerStepsAlmostAJump) {
  // Seed 2026, sample 592, recorded as a campaign does: a door seen from the right, 0.63 m away.
  // Followed as a drawer, its panel "slid" 0.13 m in one step of 0.22 m travel (59 %, just short
  // of a jump) and then stood still while the door closed: a drawer with confidence 0.57, and the
  // campaign trial drove to the wrong place. The door its hinge search finds scores higher.
  const Detected d("door_near_jump", 2026, 592, true);
  ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDoor) << d.m.reason;
  EXPECT_TRUE(d.e.success) << describe(d.e);
}

TEST(Detector, TakesADoorWhoseOpenPanelGoesUnseenNearItsHinge) {
  // Seed 2026, samples 539 (in front) and 443 (from the right), recorded as a campaign does: the
  // well-open panel returns no depth near its hinge (seen at a grazing angle), so its points
  // start 29-40 cm from the hinge line. The camera did not see through that gap, so the door
  // is not refused as "not turning about the line" (it was "unknown").
  for (const int sample : {539, 443}) {
    const Recorded rec = record_sample("door_unseen_hinge", 2026, sample, true);
    const vision::DetectionResult m = detect_with_up(rec);
    ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << sample << ": " << m.reason;
    const vision::SampleErrors e = errors_of(rec, m);
    EXPECT_TRUE(e.success) << sample << ": " << describe(e);
    EXPECT_GT(m.confidence, 0.5) << sample << ": " << m.reason;
    fs::remove_all(rec.dir);
  }
}

TEST(Detector, KeysADoorAgainAtItsWidestWhenTheKeyPlaneFallsShortOfTheHinge) {
  // Seed 2026, sample 117, from where a campaign's third look put the camera: straight in front
  // of a 45 x 18 cm door at 0.74 m. The track's key plane (frame 11, the door 45 deg open) is
  // only a strip of the panel at its free edge, where the hand is: it starts 41 cm from the
  // hinge, the camera saw through the gap, and the door was refused (the detection "unknown").
  // The panel followed about the hinge is there; keyed again at the frame it is widest open
  // (57 deg), the door is found.
  const Recorded rec = record_sample(
      "door_strip_key", 2026, 117, true,
      kinematics::Joints{0.02355581091357717, -3.0175176695587123, 1.3504201130689781,
                         1.6676895014368078, 0.7112198475472815, -0.7857916241562005});
  const vision::DetectionResult m = detect_with_up(rec);
  ASSERT_EQ(m.cls, vision::ArticulationClass::kDoor) << m.reason;
  const vision::SampleErrors e = errors_of(rec, m);
  EXPECT_TRUE(e.success) << describe(e);
  EXPECT_GE(m.confidence, 0.5) << m.reason;
  fs::remove_all(rec.dir);
}

TEST(Detector, RefusesAnEdgeMillimetresHighAsAFront) {
  // Seed 2026, sample 1310: a drawer seen from above. The strongest track is a plane 34 cm wide
  // and 9 mm high that slid out and back with the drawer (the top edge of its front); taken for
  // the front, it was a drawer with confidence 0.6 and its axis 69 deg off. It is no front.
  const Recorded rec = record_sample("edge_not_front", 2026, 1310, true);
  const vision::DetectionResult m = detect_with_up(rec);
  bool edge = false;
  for (const auto& h : m.hypotheses) {
    edge = edge || h.verdict.find("an edge, not a front") != std::string::npos;
  }
  EXPECT_TRUE(edge) << m.reason;
  if (m.cls != vision::ArticulationClass::kUnknown) {
    EXPECT_GE(std::min(m.width_m, m.height_m), 0.03) << m.reason;
    EXPECT_TRUE(errors_of(rec, m).success || m.confidence < 0.5) << m.reason;
  }
  fs::remove_all(rec.dir);
}

TEST(Detector, SaysUnknownWithAReasonWhenNothingMovedOrTheCameraMoved) {
  const Recorded rec = record("static", "thesis_two_drawers", "cabinet/lower", 0.2, false);
  // Nothing moved: every frame is the first one.
  vision::DepthSequence still = rec.seq;
  for (auto& d : still.depth_m) d = still.depth_m.front();
  vision::DetectionResult m = vision::detect(still);
  EXPECT_EQ(m.cls, vision::ArticulationClass::kUnknown);
  EXPECT_NE(m.reason.find("nothing moved"), std::string::npos) << m.reason;
  // The capture pose changed during the recording.
  vision::DepthSequence moved = rec.seq;
  moved.tcp_poses.back()[0] += 0.05;
  m = vision::detect(moved);
  EXPECT_EQ(m.cls, vision::ArticulationClass::kUnknown);
  EXPECT_NE(m.reason.find("camera moved"), std::string::npos) << m.reason;
  // No depth anywhere but in the first frame.
  vision::DepthSequence empty = rec.seq;
  for (std::size_t k = 1; k < empty.depth_m.size(); ++k) {
    std::fill(empty.depth_m[k].begin(), empty.depth_m[k].end(), std::nanf(""));
  }
  m = vision::detect(empty);
  EXPECT_EQ(m.cls, vision::ArticulationClass::kUnknown);
  EXPECT_FALSE(m.reason.empty());
  fs::remove_all(rec.dir);
}

TEST(Detector, TellsAFrontThatFillsTheViewPulledOutFromACameraThatMoved) {
  // Seed 2026, sample 132: a large drawer 0.56 m below the camera, pulled out until it fills the
  // view; 90 % of the image changed depth, which was taken for a camera that moved. The changed
  // cells are one plane in the last frame, a parallel one 20 cm farther (the closed front) and
  // what it hides in the first; the cabinet's edge beside it kept its depth.
  {
    const Detected d("fills_view", 2026, 132);
    ASSERT_EQ(d.m.cls, vision::ArticulationClass::kDrawer) << d.m.reason;
    EXPECT_TRUE(d.e.success) << describe(d.e);
  }
  // The same recording with the camera moved back 10 cm from the seventh frame on (every
  // depth farther, nothing kept): the camera moved, whatever the capture pose says.
  Recorded rec = record_sample("fills_view_moved", 2026, 132);
  for (std::size_t k = 7; k < rec.seq.depth_m.size(); ++k) {
    for (float& z : rec.seq.depth_m[k]) z += 0.1f;
  }
  const vision::DetectionResult m = detect_with_up(rec);
  EXPECT_EQ(m.cls, vision::ArticulationClass::kUnknown) << m.reason;
  EXPECT_NE(m.reason.find("camera moved"), std::string::npos) << m.reason;
  fs::remove_all(rec.dir);
}

TEST(DepthSequence, BadDemonstrationsAreClearErrors) {
  const Recorded rec = record("bad", "thesis_two_drawers", "cabinet/lower", 0.2, false);
  const auto meta_text = [&] {
    std::ifstream in(rec.dir / "meta.json");
    return nlohmann::json::parse(in);
  };
  const auto write_meta = [&](const nlohmann::json& j) {
    std::ofstream(rec.dir / "meta.json") << j.dump();
  };
  const nlohmann::json original = meta_text();
  const auto expect_error = [&](const std::string& needle) {
    try {
      (void)vision::load_depth_sequence(rec.dir);
      ADD_FAILURE() << "expected an InputError mentioning " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  nlohmann::json j = original;
  j["frames"] = nlohmann::json(
      std::vector<nlohmann::json>(original["frames"].begin(), original["frames"].begin() + 3));
  write_meta(j);
  expect_error("at least 5");
  j = original;
  j["depth_scale_m"] = 1.0;
  write_meta(j);
  expect_error("depth_scale_m");
  j = original;
  fs::remove(rec.dir / original["frames"][2]["depth"].get<std::string>());
  write_meta(j);
  expect_error(original["frames"][2]["depth"].get<std::string>());
  fs::remove_all(rec.dir);

  // A recording whose depth is zero everywhere (the stream was off).
  const fs::path dark = temp_dir("zero_depth");
  recording::DemonstrationMeta meta;
  meta.intrinsics = {64, 48, 60.0, 60.0, 32.0, 24.0};
  {
    recording::DemonstrationWriter writer(dark, meta);
    recording::Frame f;
    f.width = 64;
    f.height = 48;
    f.rgb.assign(64 * 48 * 3, 128);
    f.depth.assign(64 * 48, 0);
    for (int k = 0; k < 6; ++k) writer.add(f, 0.1 * k, {0.1, 0.2, 0.3, 0, 0, 0}, {});
  }
  try {
    (void)vision::load_depth_sequence(dark);
    ADD_FAILURE() << "expected an InputError for a recording without depth";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no depth image"), std::string::npos) << e.what();
  }
  fs::remove_all(dark);
}
