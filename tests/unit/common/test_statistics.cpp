#include "core/common/statistics.hpp"

#include <gtest/gtest.h>

using drawerbench::percentile;

TEST(Percentile, InterpolatesBetweenTheNearestRanks) {
  EXPECT_DOUBLE_EQ(percentile({}, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(percentile({4.0}, 0.99), 4.0);
  EXPECT_DOUBLE_EQ(percentile({3.0, 1.0, 2.0}, 0.5), 2.0);       // unsorted input
  EXPECT_DOUBLE_EQ(percentile({1.0, 2.0, 3.0, 4.0}, 0.5), 2.5);  // even count: the middle two
  EXPECT_DOUBLE_EQ(percentile({0.0, 10.0}, 0.95), 9.5);
  EXPECT_DOUBLE_EQ(percentile({1.0, 2.0}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile({1.0, 2.0}, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(percentile({1.0, 2.0}, 7.0), 2.0);  // clamped to 0..1
}
