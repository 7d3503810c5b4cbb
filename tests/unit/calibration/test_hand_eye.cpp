// Hand-eye calibration on synthetic samples whose truth is known exactly.
#include <gtest/gtest.h>

#include <random>

#include "core/calibration/collection.hpp"
#include "core/calibration/hand_eye.hpp"
#include "core/common/input_error.hpp"

namespace drawerbench::calibration {
namespace {

CameraIntrinsics l515() {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = 606.77;
  k.fy = 607.19;
  k.cx = 319.81;
  k.cy = 236.51;
  return k;
}

struct Truth {
  Eigen::Isometry3d T_T_C = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_B_board = Eigen::Isometry3d::Identity();
};

Truth truth() {
  Truth t;
  t.T_T_C = Eigen::Translation3d(-0.06, 0.06, 0.06) *
            Eigen::AngleAxisd(-3.0 * M_PI / 4.0, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX());
  t.T_B_board = Eigen::Translation3d(0.1, -0.7, 0.1) *
                Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitX());
  return t;
}

// A camera pose looking at the board centre from `distance`, tilted by `tilt` about the
// direction `azimuth`, rolled by `roll`.
Eigen::Isometry3d camera_at(const Truth& t, const BoardConfig& b, double tilt, double azimuth,
                            double roll, double distance) {
  const Eigen::Vector3d centre =
      t.T_B_board * Eigen::Vector3d(b.width_m() / 2, b.height_m() / 2, 0);
  const Eigen::Vector3d dir(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth),
                            -std::cos(tilt));
  const Eigen::Vector3d pos = centre + t.T_B_board.linear() * dir * distance;
  const Eigen::Vector3d z = (centre - pos).normalized();
  Eigen::Vector3d x = t.T_B_board.linear().col(0);
  x = Eigen::AngleAxisd(roll, z) * (x - x.dot(z) * z).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = pos;
  return T;
}

HandEyeSample sample_from(const Truth& t, const BoardConfig& b, const CameraIntrinsics& k,
                          const Eigen::Isometry3d& T_B_C, double noise_px, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, noise_px);
  HandEyeSample s;
  s.T_B_T = T_B_C * t.T_T_C.inverse();
  const auto corners = board_corners(b);
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector3d p = T_B_C.inverse() * (t.T_B_board * corners[i]);
    Eigen::Vector2d uv = k.project(p);
    if (noise_px > 0) uv += Eigen::Vector2d(n(rng), n(rng));
    s.detection.ids.push_back(static_cast<int>(i));
    s.detection.image_points.push_back(uv);
    s.detection.object_points.push_back(corners[i]);
  }
  return s;
}

std::vector<HandEyeSample> diverse_samples(const Truth& t, const BoardConfig& b, int count,
                                           double noise_px, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<HandEyeSample> out;
  for (int i = 0; i < count; ++i) {
    const Eigen::Isometry3d T_B_C = camera_at(t, b, 0.15 + 0.45 * u(rng), 2.4 * i + u(rng),
                                              (u(rng) - 0.5) * 0.9, 0.4 + 0.2 * u(rng));
    out.push_back(sample_from(t, b, l515(), T_B_C, noise_px, rng));
    out.back().name = "sample " + std::to_string(i);
  }
  return out;
}

TEST(HandEye, RecoversTheTruthFromExactCorners) {
  const Truth t = truth();
  const BoardConfig b;
  const HandEyeResult r = solve_hand_eye(diverse_samples(t, b, 12, 0.0, 1), l515());
  EXPECT_EQ(r.method, "refined");
  EXPECT_LT(translation_difference_m(r.T_T_C, t.T_T_C), 1e-6);
  EXPECT_LT(rotation_difference_deg(r.T_T_C, t.T_T_C), 1e-4);
  EXPECT_LT(translation_difference_m(r.T_B_board, t.T_B_board), 1e-6);
  EXPECT_LT(r.reprojection_px, 1e-4);
  ASSERT_EQ(r.methods.size(), 5U);
  for (const auto& m : r.methods) {
    ASSERT_TRUE(m.ok) << m.method << ": " << m.error;
    EXPECT_LT(translation_difference_m(m.T_T_C, t.T_T_C), 1e-4) << m.method;
  }
  EXPECT_TRUE(r.diversity.sufficient);
}

TEST(HandEye, RefinementBeatsTheClosedFormsUnderCornerNoise) {
  const Truth t = truth();
  const BoardConfig b;
  double refined = 0.0, best_closed = 0.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const HandEyeResult r = solve_hand_eye(diverse_samples(t, b, 15, 0.3, seed), l515());
    refined += translation_difference_m(r.T_T_C, t.T_T_C);
    double best = 1e9;
    for (const auto& m : r.methods) {
      if (m.ok) best = std::min(best, translation_difference_m(m.T_T_C, t.T_T_C));
    }
    best_closed += best;
    EXPECT_LT(translation_difference_m(r.T_T_C, t.T_T_C), 1e-3);
    EXPECT_LT(rotation_difference_deg(r.T_T_C, t.T_T_C), 0.1);
    EXPECT_GT(r.sigma_translation_m, 0.0);
    EXPECT_LT(r.sigma_translation_m, 2e-3);
  }
  EXPECT_LT(refined, best_closed);
}

TEST(HandEye, AStaleRobotPoseIsFlaggedAsAnOutlier) {
  const Truth t = truth();
  const BoardConfig b;
  auto samples = diverse_samples(t, b, 14, 0.2, 3);
  // Sample 5 paired with the robot pose of sample 6 (the classic stale-pose bug).
  samples[5].T_B_T = samples[6].T_B_T;
  const HandEyeResult r = solve_hand_eye(samples, l515());
  EXPECT_TRUE(r.samples[5].outlier);
  EXPECT_GT(r.samples[5].rms_px, 5.0);
  int outliers = 0;
  for (const auto& s : r.samples) outliers += s.outlier ? 1 : 0;
  EXPECT_EQ(outliers, 1);
  EXPECT_LT(translation_difference_m(r.T_T_C, t.T_T_C), 1e-3);
}

TEST(HandEye, DegenerateRotationsAreRefusedWithAHint) {
  const Truth t = truth();
  const BoardConfig b;
  std::mt19937_64 rng(1);
  // Every sample rolled about the optical axis only: rotations about one axis.
  std::vector<HandEyeSample> roll_only;
  for (int i = 0; i < 8; ++i) {
    roll_only.push_back(
        sample_from(t, b, l515(), camera_at(t, b, 0.0, 0.0, -0.6 + 0.15 * i, 0.5), 0.0, rng));
  }
  try {
    solve_hand_eye(roll_only, l515());
    ADD_FAILURE() << "degenerate rotations accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nearly the same axis"), std::string::npos) << e.what();
  }
  // Tiny rotations.
  std::vector<HandEyeSample> small;
  for (int i = 0; i < 8; ++i) {
    small.push_back(sample_from(t, b, l515(),
                                camera_at(t, b, 0.02 * (i % 3), 1.3 * i, 0.01 * i, 0.5), 0.0, rng));
  }
  try {
    solve_hand_eye(small, l515());
    ADD_FAILURE() << "tiny rotations accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tilt the tool"), std::string::npos) << e.what();
  }
  const DiversityReport good = check_pose_diversity([&] {
    std::vector<Eigen::Isometry3d> v;
    for (const auto& s : diverse_samples(t, b, 10, 0.0, 2)) v.push_back(s.T_B_T);
    return v;
  }());
  EXPECT_TRUE(good.sufficient);
  EXPECT_GT(good.max_rotation_deg, 20.0);
}

TEST(HandEye, TooFewOrUnusableSamplesAreNamed) {
  const Truth t = truth();
  const BoardConfig b;
  auto samples = diverse_samples(t, b, 6, 0.0, 4);
  samples[2].detection = BoardDetection{};
  samples[2].detection.problem = "board not found: 0 ArUco markers of DICT_5X5_100 seen";
  samples[3].detection = BoardDetection{};
  samples[3].detection.problem = "board partly seen: 3 corners (at least 6 needed)";
  try {
    solve_hand_eye(samples, l515());
    ADD_FAILURE();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("4 of 6 samples are usable"), std::string::npos) << m;
    EXPECT_NE(m.find("sample 2: board not found"), std::string::npos) << m;
    EXPECT_NE(m.find("sample 3: board partly seen"), std::string::npos) << m;
  }
  // A broken robot pose is left out and marked; the other samples still give the result.
  auto nan_pose = diverse_samples(t, b, 7, 0.0, 5);
  nan_pose[0].T_B_T.translation().x() = std::nan("");
  const HandEyeResult r = solve_hand_eye(nan_pose, l515());
  EXPECT_TRUE(r.samples[0].outlier);
  EXPECT_LT(translation_difference_m(r.T_T_C, t.T_T_C), 1e-5);
}

// ---------------------------------------------------------------- guided collection

class FakeRobot : public CalibrationRobot {
 public:
  RobotReading read() override {
    RobotReading r;
    r.T_B_T = pose;
    r.max_joint_speed = speed;
    r.timestamp_s = time;
    if (drift_per_read > 0) pose.translation().x() += drift_per_read;
    return r;
  }
  void move_to(const kinematics::Joints&) override {}
  void wait(double s) override { time += s; }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double speed = 0.0, time = 0.0, drift_per_read = 0.0;
};

class FakeCamera : public CalibrationCamera {
 public:
  std::optional<GreyImage> grab() override { return image; }
  std::optional<GreyImage> image;
};

TEST(Collection, SamplesTakenWhileTheRobotMovesAreRejected) {
  const BoardConfig b;
  FakeCamera camera;
  camera.image = render_board(b, 60.0, 0.01);  // a flat view of the whole board
  CameraIntrinsics k = l515();
  k.width = camera.image->width;
  k.height = camera.image->height;
  k.cx = k.width / 2.0;
  k.cy = k.height / 2.0;
  FakeRobot robot;
  CollectOptions o;
  const SampleAttempt ok = collect_sample(robot, camera, b, k, o, "still");
  EXPECT_TRUE(ok.accepted) << ok.reason;
  EXPECT_EQ(ok.sample.detection.size(), static_cast<std::size_t>(b.corner_count()));

  FakeRobot moving;
  moving.speed = 0.05;
  o.still_timeout_s = 0.5;
  const SampleAttempt never_still = collect_sample(moving, camera, b, k, o, "moving");
  EXPECT_FALSE(never_still.accepted);
  EXPECT_NE(never_still.reason.find("did not come to rest"), std::string::npos);

  FakeRobot creeping;  // joint speed reads as zero, but the pose changes during the image
  creeping.drift_per_read = 0.001;
  const SampleAttempt moved = collect_sample(creeping, camera, b, k, o, "creeping");
  EXPECT_FALSE(moved.accepted);
  EXPECT_NE(moved.reason.find("moved while the image was taken"), std::string::npos);

  FakeCamera blind;
  const SampleAttempt none = collect_sample(robot, blind, b, k, o, "no image");
  EXPECT_FALSE(none.accepted);
  EXPECT_NE(none.reason.find("no image"), std::string::npos);

  FakeCamera white;
  white.image =
      GreyImage{k.width, k.height,
                std::vector<std::uint8_t>(static_cast<std::size_t>(k.width * k.height), 255)};
  const SampleAttempt not_found = collect_sample(robot, white, b, k, o, "white wall");
  EXPECT_FALSE(not_found.accepted);
  EXPECT_NE(not_found.reason.find("board not found"), std::string::npos);
}

}  // namespace
}  // namespace drawerbench::calibration
