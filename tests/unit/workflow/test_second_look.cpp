// When the detector's model is looked at again from in front, and which look is acted on.
#include <gtest/gtest.h>

#include <cmath>

#include "core/workflow/second_look.hpp"

namespace drawerbench::workflow {
namespace {

recording::CameraIntrinsics l515() {
  recording::CameraIntrinsics c;
  c.width = 640;
  c.height = 480;
  c.fx = 606.77;
  c.fy = 607.19;
  c.cx = 319.81;
  c.cy = 236.51;
  return c;
}

// A drawer `distance` in front of the camera, its normal turned `off_deg` from the line of
// sight about the camera's y (the image's vertical).
vision::DetectionResult drawer(double distance, double off_deg, double confidence = 0.9) {
  vision::DetectionResult m;
  m.cls = vision::ArticulationClass::kDrawer;
  m.confidence = confidence;
  m.width_m = 0.4;
  m.height_m = 0.15;
  const double a = off_deg * M_PI / 180.0;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(std::sin(a), 0, std::cos(a));  // x_A: into the cabinet
  R.col(2) = Eigen::Vector3d(0, -1, 0);                     // z_A: up (image up)
  R.col(1) = R.col(2).cross(R.col(0));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(0, 0, distance);
  m.T_C_A = T.matrix();
  m.states_m = {0.0, 0.1, 0.22, 0.0};
  m.reason = "a plane moved along its normal and back: prismatic";
  return m;
}

TEST(SecondLook, AConfidentFrontSeenStraightOnAndWholeIsActedOnAsItIs) {
  EXPECT_FALSE(second_look_target(drawer(0.8, 0.0), l515(), std::nullopt).has_value());
  EXPECT_FALSE(second_look_target(drawer(0.8, 30.0), l515(), std::nullopt).has_value());
}

TEST(SecondLook, AnObliqueUnsureOrCutFrontIsLookedAtAgain) {
  const auto oblique = second_look_target(drawer(0.8, 50.0), l515(), std::nullopt);
  ASSERT_TRUE(oblique.has_value());
  EXPECT_EQ(oblique->why, "seen 50 deg off its normal");
  EXPECT_EQ(oblique->hypothesis, -1);
  EXPECT_FALSE(oblique->door);
  EXPECT_NEAR(oblique->travel_m, 0.22, 1e-12);
  EXPECT_NEAR(oblique->width_m, 0.4, 1e-12);
  EXPECT_TRUE(oblique->T_C_A.isApprox(Eigen::Isometry3d(drawer(0.8, 50.0).T_C_A)));

  const auto unsure = second_look_target(drawer(0.8, 0.0, 0.42), l515(), std::nullopt);
  ASSERT_TRUE(unsure.has_value());
  EXPECT_EQ(unsure->why, "confidence 0.42, below 0.50");

  // 0.4 m wide at 0.3 m spans 809 px: the front runs out of the 640 px image.
  const auto cut = second_look_target(drawer(0.3, 0.0), l515(), std::nullopt);
  ASSERT_TRUE(cut.has_value());
  EXPECT_EQ(cut->why, "the front runs out of the image");

  const auto all = second_look_target(drawer(0.3, 50.0, 0.2), l515(), std::nullopt);
  ASSERT_TRUE(all.has_value());
  EXPECT_EQ(all->why,
            "confidence 0.20, below 0.50, seen 50 deg off its normal, the front runs out of the "
            "image");
}

TEST(SecondLook, UnknownLooksAtItsLikeliestFrontOrAtNothing) {
  vision::DetectionResult m;
  m.cls = vision::ArticulationClass::kUnknown;
  m.reason = "no articulated part: moved in a jump";
  // Nothing to look at: no hypotheses.
  EXPECT_FALSE(second_look_target(m, l515(), std::nullopt).has_value());
  const vision::DetectionResult d = drawer(0.9, 40.0);
  vision::Hypothesis door;
  door.cls = vision::ArticulationClass::kDoor;
  door.score = 5.0;
  door.width_m = 0.45;
  door.height_m = 0.6;
  door.T_C_A = d.T_C_A;
  door.states = {0.0, 0.5, 0.9};
  vision::Hypothesis tiny = door;  // the arm's slice: too small for a front, and scored higher
  tiny.score = 9.0;
  tiny.width_m = 0.04;
  vision::Hypothesis rigid = door;  // not a part
  rigid.cls = vision::ArticulationClass::kUnknown;
  rigid.score = 20.0;
  m.hypotheses = {tiny, rigid, door};
  const auto t = second_look_target(m, l515(), std::nullopt);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->hypothesis, 2);
  EXPECT_TRUE(t->door);
  EXPECT_NEAR(t->width_m, 0.45, 1e-12);
  EXPECT_DOUBLE_EQ(t->travel_m, 0.0);
  EXPECT_NE(t->why.find("moved in a jump"), std::string::npos) << t->why;
  EXPECT_NE(t->why.find("hypothesis 2 (door, 0.45 x 0.60 m)"), std::string::npos) << t->why;
  // Every plausible front, the likeliest first: the next is looked at when the first was.
  vision::Hypothesis other = door;
  other.score = 1.0;
  other.width_m = 0.3;
  m.hypotheses = {tiny, other, rigid, door};
  const auto all = second_look_targets(m, l515(), std::nullopt);
  ASSERT_EQ(all.size(), 2U);
  EXPECT_EQ(all[0].hypothesis, 3);
  EXPECT_EQ(all[1].hypothesis, 1);
  EXPECT_NEAR(all[1].width_m, 0.3, 1e-12);
  EXPECT_NE(all[1].why.find("hypothesis 1 (door, 0.30 x 0.60 m)"), std::string::npos) << all[1].why;
  EXPECT_EQ(second_look_target(m, l515(), std::nullopt)->hypothesis, 3);
  // A drawer or door model has one front to look at: its own.
  EXPECT_EQ(second_look_targets(drawer(0.8, 50.0), l515(), std::nullopt).size(), 1U);
  EXPECT_TRUE(second_look_targets(drawer(0.8, 0.0), l515(), std::nullopt).empty());
  m.hypotheses = {tiny, rigid, door};
  // With up known, a plane facing up (a shelf, the floor) is no front. Its normal x_A is
  // (sin 40, 0, cos 40) in the camera: up along it is refused, the image's up is fine.
  const Eigen::Vector3d up_along_normal(std::sin(40.0 * M_PI / 180.0), 0,
                                        std::cos(40.0 * M_PI / 180.0));
  EXPECT_FALSE(second_look_target(m, l515(), up_along_normal).has_value());
  EXPECT_TRUE(second_look_target(m, l515(), Eigen::Vector3d(0, -1, 0)).has_value());
}

TEST(SecondLook, ActsOnTheSecondLookWhenItIsConfidentElseOnTheBetter) {
  const vision::DetectionResult sure = drawer(0.8, 0.0, 0.9), unsure = drawer(0.8, 50.0, 0.4);
  vision::DetectionResult unknown;
  unknown.cls = vision::ArticulationClass::kUnknown;
  EXPECT_TRUE(prefer_second_look(unsure, sure));
  EXPECT_TRUE(prefer_second_look(sure, sure));     // from in front: the better view
  EXPECT_FALSE(prefer_second_look(sure, unsure));  // confident first, unsure second
  EXPECT_FALSE(prefer_second_look(sure, unknown));
  EXPECT_TRUE(prefer_second_look(unknown, unsure));  // something beats nothing
  EXPECT_FALSE(prefer_second_look(unsure, unknown));
  EXPECT_TRUE(prefer_second_look(drawer(0.8, 50.0, 0.3), unsure));  // the more confident
  EXPECT_FALSE(prefer_second_look(unsure, drawer(0.8, 50.0, 0.3)));
}

}  // namespace
}  // namespace drawerbench::workflow
