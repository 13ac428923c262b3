// The worker's cache of pipelines per detector settings (server/detect/settings_cache.hpp), with
// values that count their making: a lookup of cached settings makes nothing, new settings make one,
// and beyond the capacity the least recently used is dropped (and made again when it comes back).
#include "server/detect/settings_cache.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace fogbot::server::detect {
namespace {

vision::DetectorConfig settings(float decimate, bool roi = true) {
  vision::DetectorConfig c;
  c.quad_decimate = decimate;
  c.use_roi = roi;
  return c;
}

// Values are the order of their making: 1, 2, 3...
struct Maker {
  int made = 0;
  int operator()(const vision::DetectorConfig&) { return ++made; }
};

TEST(SettingsCache, CachedSettingsAreHitsAndNewOnesAreBuiltOnce) {
  SettingsCache<int> cache(4);
  Maker make;
  // Two nodes' settings interleaved, as two nodes sharing a worker send them: a build at the first
  // job of each (2), every other job a hit (6 - 2 = 4).
  const std::vector<float> jobs = {2, 3, 2, 3, 3, 2};
  std::vector<int> values;
  for (float d : jobs) values.push_back(cache.get(settings(d), make));
  EXPECT_EQ(values, (std::vector<int>{1, 2, 1, 2, 2, 1}));
  EXPECT_EQ(make.made, 2);
  EXPECT_EQ(cache.stats().built, 2u);
  EXPECT_EQ(cache.stats().hits, 4u);
  EXPECT_EQ(cache.stats().evicted, 0u);
  EXPECT_EQ(cache.size(), 2u);
}

TEST(SettingsCache, EverySettingTheJobCarriesIsPartOfTheKey) {
  SettingsCache<int> cache(8);
  Maker make;
  cache.get(settings(2), make);
  cache.get(settings(2, false), make);  // ROI off: other settings
  vision::DetectorConfig hamming = settings(2);
  hamming.max_hamming = 1;
  cache.get(hamming, make);
  vision::DetectorConfig threads = settings(2);
  threads.threads = 4;  // not a job's setting (the worker's own): the same pipeline
  EXPECT_EQ(cache.get(threads, make), 1);
  EXPECT_EQ(make.made, 3);
  EXPECT_TRUE(cache.contains(hamming));
  EXPECT_FALSE(cache.contains(settings(3)));
}

TEST(SettingsCache, BeyondItsCapacityTheLeastRecentlyUsedIsDroppedAndBuiltAgain) {
  SettingsCache<int> cache(2);
  Maker make;
  EXPECT_EQ(cache.get(settings(2), make), 1);
  EXPECT_EQ(cache.get(settings(3), make), 2);
  EXPECT_EQ(cache.get(settings(2), make), 1);  // 2 is now the most recent, 3 the least
  EXPECT_EQ(cache.get(settings(4), make), 3);  // drops 3
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_TRUE(cache.contains(settings(2)));
  EXPECT_FALSE(cache.contains(settings(3)));
  EXPECT_EQ(cache.get(settings(3), make), 4);  // made again; drops 2
  EXPECT_FALSE(cache.contains(settings(2)));
  EXPECT_EQ(cache.stats().built, 4u);
  EXPECT_EQ(cache.stats().evicted, 2u);
  EXPECT_EQ(cache.stats().hits, 1u);
  // Three settings in turn through a cache of two: every lookup misses (the bound holds, at a cost).
  for (int round = 0; round < 3; ++round) {
    for (float d : {5.0f, 6.0f, 7.0f}) cache.get(settings(d), make);
  }
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_EQ(cache.stats().built, 4u + 9u);
}

TEST(SettingsCache, AMakeThatThrowsLeavesTheCacheAsItWas) {
  SettingsCache<int> cache(1);
  Maker make;
  cache.get(settings(2), make);
  EXPECT_THROW(cache.get(settings(3), [](const vision::DetectorConfig&) -> int { throw std::runtime_error("no"); }),
               std::runtime_error);
  EXPECT_TRUE(cache.contains(settings(2)));
  EXPECT_EQ(cache.size(), 1u);
  EXPECT_EQ(cache.stats().evicted, 0u);
}

TEST(SettingsCache, RefusesACapacityOutOfRange) {
  EXPECT_THROW(SettingsCache<int>{0}, std::invalid_argument);
  EXPECT_THROW(SettingsCache<int>{kMaxCachedSettings + 1}, std::invalid_argument);
  EXPECT_NO_THROW(SettingsCache<int>{kMaxCachedSettings});
}

}  // namespace
}  // namespace fogbot::server::detect
