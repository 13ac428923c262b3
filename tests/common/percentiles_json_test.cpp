#include "common/percentiles_json.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace fogbot::stats {
namespace {

TEST(PercentilesJson, ChosenStatisticsWithSuffix) {
  // 1 2 3 4: median rank 2 = 2, p99 rank ceil(3.96) = 4.
  const Percentiles p = summarize(std::vector<double>{4, 3, 2, 1});
  const nlohmann::json j = to_json(p, {Stat::median, Stat::p99, Stat::max}, "_us");
  EXPECT_EQ(j, (nlohmann::json{{"count", 4}, {"median_us", 2.0}, {"p99_us", 4.0}, {"max_us", 4.0}}));
}

TEST(PercentilesJson, NoSuffix) {
  const Percentiles p = summarize(std::vector<double>{1.5});
  const nlohmann::json j = to_json(p, {Stat::min, Stat::median, Stat::p90, Stat::p95, Stat::p99, Stat::max});
  EXPECT_EQ(j, (nlohmann::json{{"count", 1},
                               {"min", 1.5},
                               {"median", 1.5},
                               {"p90", 1.5},
                               {"p95", 1.5},
                               {"p99", 1.5},
                               {"max", 1.5}}));
}

TEST(PercentilesJson, EmptyIsCountAlone) {
  EXPECT_EQ(to_json(summarize({}), {Stat::median, Stat::max}, "_ms"), (nlohmann::json{{"count", 0}}));
}

}  // namespace
}  // namespace fogbot::stats
