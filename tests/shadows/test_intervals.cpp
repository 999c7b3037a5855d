// The interval helpers of intervals.hpp: total lengths, finite and unbounded.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "haze/shadows/intervals.hpp"

using haze::shadows::Interval;

TEST(Intervals, TotalLength) {
  const std::vector<Interval> v{{0, 2.5}, {5, 6}};
  EXPECT_DOUBLE_EQ(haze::shadows::total_length(v), 3.5);
}

TEST(Intervals, UnboundedLength) {
  std::vector<Interval> v{{1, std::numeric_limits<double>::infinity()}};
  EXPECT_TRUE(std::isinf(haze::shadows::total_length(v)));
}
