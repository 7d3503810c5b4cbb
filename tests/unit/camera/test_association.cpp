// Pairing colour and depth by timestamp (what TUM import and the bag source use).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/camera/association.hpp"

namespace drawerbench::camera {
namespace {

using Pairs = std::vector<std::pair<std::size_t, std::size_t>>;

TEST(CameraAssociation, PairsNearestWithinTolerance) {
  const std::vector<double> rgb = {1.000, 1.033, 1.066, 1.100};
  const std::vector<double> depth = {1.004, 1.030, 1.095, 1.103};
  // 1.066 has no depth within 0.02 s (1.095 is 0.029 away); 1.100 takes 1.103 over 1.095.
  EXPECT_EQ(associate_by_timestamp(rgb, depth, 0.02), (Pairs{{0, 0}, {1, 1}, {3, 3}}));
}

TEST(CameraAssociation, ToleranceIsInclusiveAndNarrowsThePairs) {
  const std::vector<double> rgb = {10.0, 20.0};
  const std::vector<double> depth = {10.015, 20.025};
  EXPECT_EQ(associate_by_timestamp(rgb, depth, 0.02), (Pairs{{0, 0}}));
  EXPECT_EQ(associate_by_timestamp(rgb, depth, 0.03), (Pairs{{0, 0}, {1, 1}}));
  EXPECT_TRUE(associate_by_timestamp(rgb, depth, 0.01).empty());
  EXPECT_TRUE(associate_by_timestamp({5.0}, {5.0}, 0.0) == (Pairs{{0, 0}}));
}

TEST(CameraAssociation, EachImageIsUsedOnceClosestFirst) {
  // Two colour images near one depth image: the closer one gets it, the other stays unpaired.
  EXPECT_EQ(associate_by_timestamp({1.000, 1.010}, {1.008}, 0.02), (Pairs{{1, 0}}));
  EXPECT_EQ(associate_by_timestamp({1.008}, {1.000, 1.010}, 0.02), (Pairs{{0, 1}}));
}

TEST(CameraAssociation, NeverCrosses) {
  // Closest first pairs colour 0 with depth 1 (3 ms), then colour 1 with depth 0 (22 ms, within
  // 30 ms): that pair would play depth backwards, so it is dropped.
  const std::vector<double> rgb = {1.000, 1.012};
  const std::vector<double> depth = {0.990, 1.003};
  EXPECT_EQ(associate_by_timestamp(rgb, depth, 0.03), (Pairs{{0, 1}}));
}

TEST(CameraAssociation, EmptyStreamsAndTheClosestGap) {
  EXPECT_TRUE(associate_by_timestamp({}, {1.0}, 0.02).empty());
  EXPECT_TRUE(associate_by_timestamp({1.0}, {}, 0.02).empty());
  EXPECT_TRUE(std::isinf(closest_gap_s({1.0}, {})));
  EXPECT_NEAR(closest_gap_s({1.0, 2.0}, {1.3, 2.05}), 0.05, 1e-12);
  EXPECT_THROW(associate_by_timestamp({1.0}, {1.0}, -0.1), std::invalid_argument);
  EXPECT_THROW(associate_by_timestamp({1.0}, {1.0}, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace drawerbench::camera
