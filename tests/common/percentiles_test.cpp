// Nearest-rank percentiles: the value at 1-based rank max(1, ceil(q n)) of the sorted sample.
#include "common/percentiles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace fogbot::stats {
namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(Percentile, FiveValuesByHand) {
  // Sorted 1 2 3 4 5 (n = 5), given unsorted.
  const std::vector<double> v = {4, 1, 5, 3, 2};
  EXPECT_DOUBLE_EQ(percentile(v, 0.0), 1);   // rank max(1, ceil(0)) = 1: the minimum
  EXPECT_DOUBLE_EQ(percentile(v, 0.2), 1);   // ceil(0.2 * 5) = 1
  EXPECT_DOUBLE_EQ(percentile(v, 0.21), 2);  // ceil(1.05) = 2
  EXPECT_DOUBLE_EQ(percentile(v, 0.5), 3);   // ceil(2.5) = 3
  EXPECT_DOUBLE_EQ(percentile(v, 0.9), 5);   // ceil(4.5) = 5
  EXPECT_DOUBLE_EQ(percentile(v, 1.0), 5);   // rank n: the maximum
}

TEST(Percentile, EvenCountMedianIsTheLowerMiddle) {
  // 10 20 30 40: median rank ceil(0.5 * 4) = 2 -> 20 (never the interpolated 25).
  const std::vector<double> v = {40, 10, 30, 20};
  EXPECT_DOUBLE_EQ(percentile(v, 0.5), 20);
  EXPECT_DOUBLE_EQ(percentile(v, 0.75), 30);  // ceil(3) = 3
  EXPECT_DOUBLE_EQ(percentile(v, 0.76), 40);  // ceil(3.04) = 4
}

TEST(Percentile, RankOfAnInexactProductIsNotRoundedUp) {
  // 0.7 * 10 is 7.000000000000001 in doubles; the rank is 7 (value 7), not 8.
  std::vector<double> v;
  for (int i = 1; i <= 10; ++i) v.push_back(i);
  EXPECT_DOUBLE_EQ(percentile(v, 0.7), 7);
  EXPECT_DOUBLE_EQ(percentile(v, 0.3), 3);  // 0.3 * 10 = 3.0000000000000004
  EXPECT_DOUBLE_EQ(percentile(v, 0.9), 9);
  EXPECT_DOUBLE_EQ(percentile(v, 0.91), 10);  // ceil(9.1) = 10
}

TEST(Percentile, OutOfRangeFractionIsClamped) {
  const std::vector<double> v = {3, 1, 2};
  EXPECT_DOUBLE_EQ(percentile(v, -0.5), 1);
  EXPECT_DOUBLE_EQ(percentile(v, 1.5), 3);
}

TEST(Percentile, EmptyAndOnlyNanGiveZero) {
  EXPECT_DOUBLE_EQ(percentile(std::vector<double>{}, 0.5), 0);
  EXPECT_DOUBLE_EQ(percentile(std::vector<double>{kNan, kNan}, 0.5), 0);
  EXPECT_DOUBLE_EQ(percentile_of_sorted({}, 0.99), 0);
}

TEST(Percentile, NanIsIgnored) {
  // Without the NaN: 1 2 3, median rank ceil(1.5) = 2 -> 2.
  const std::vector<double> v = {3, kNan, 1, 2};
  EXPECT_DOUBLE_EQ(percentile(v, 0.5), 2);
  EXPECT_DOUBLE_EQ(percentile(v, 1.0), 3);
}

TEST(Percentile, OfSortedDoesNotSort) {
  // The caller promises ascending order; the value at rank ceil(0.5 * 3) = 2 is read as it stands.
  const std::vector<double> sorted = {1, 2, 3};
  EXPECT_DOUBLE_EQ(percentile_of_sorted(sorted, 0.5), 2);
  EXPECT_DOUBLE_EQ(percentile_of_sorted(sorted, 0.0), 1);
  EXPECT_DOUBLE_EQ(percentile_of_sorted(sorted, 1.0), 3);
}

TEST(Summarize, OneToHundred) {
  // 100 down to 1: median rank 50 = 50, p90 rank 90 = 90, p95 = 95, p99 = 99, min 1, max 100.
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  const Percentiles p = summarize(v);
  EXPECT_EQ(p.count, 100u);
  EXPECT_DOUBLE_EQ(p.min, 1);
  EXPECT_DOUBLE_EQ(p.median, 50);
  EXPECT_DOUBLE_EQ(p.p90, 90);
  EXPECT_DOUBLE_EQ(p.p95, 95);
  EXPECT_DOUBLE_EQ(p.p99, 99);
  EXPECT_DOUBLE_EQ(p.max, 100);
}

TEST(Summarize, SmallSampleTailIsTheMaximum) {
  // 7 values 1..7: p90 rank ceil(6.3) = 7, p95 ceil(6.65) = 7, p99 ceil(6.93) = 7 -> all 7; median rank 4.
  const std::vector<double> v = {7, 6, 5, 4, 3, 2, 1};
  const Percentiles p = summarize(v);
  EXPECT_DOUBLE_EQ(p.median, 4);
  EXPECT_DOUBLE_EQ(p.p90, 7);
  EXPECT_DOUBLE_EQ(p.p95, 7);
  EXPECT_DOUBLE_EQ(p.p99, 7);
}

TEST(Summarize, EmptyIsAllZero) {
  const Percentiles p = summarize({});
  EXPECT_EQ(p.count, 0u);
  EXPECT_DOUBLE_EQ(p.min, 0);
  EXPECT_DOUBLE_EQ(p.median, 0);
  EXPECT_DOUBLE_EQ(p.p99, 0);
  EXPECT_DOUBLE_EQ(p.max, 0);
}

TEST(Summarize, OneValueIsEveryStatistic) {
  // NaN ignored: 7.5 alone is rank 1 for every q.
  const Percentiles p = summarize(std::vector<double>{kNan, 7.5, kNan});
  EXPECT_EQ(p.count, 1u);
  EXPECT_DOUBLE_EQ(p.min, 7.5);
  EXPECT_DOUBLE_EQ(p.median, 7.5);
  EXPECT_DOUBLE_EQ(p.p90, 7.5);
  EXPECT_DOUBLE_EQ(p.p99, 7.5);
  EXPECT_DOUBLE_EQ(p.max, 7.5);
}

TEST(Summarize, NegativeValuesAndDuplicates) {
  // Sorted -2 -2 0 5: median rank 2 = -2, p90 rank ceil(3.6) = 4 = 5.
  const Percentiles p = summarize(std::vector<double>{0, -2, 5, -2});
  EXPECT_EQ(p.count, 4u);
  EXPECT_DOUBLE_EQ(p.min, -2);
  EXPECT_DOUBLE_EQ(p.median, -2);
  EXPECT_DOUBLE_EQ(p.p90, 5);
}

}  // namespace
}  // namespace fogbot::stats
