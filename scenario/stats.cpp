#include "scenario/stats.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace fogbot::scenario {
namespace {

int64_t median_of(std::vector<int64_t> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

}  // namespace

MemoryTrend analyze_memory(const std::vector<MemorySample>& samples, const MemoryTrendConfig& config) {
  MemoryTrend trend;
  std::vector<int64_t> rss;
  double first_at_s = 0, last_at_s = 0;
  for (const auto& s : samples) {
    trend.peak_hwm_kib = std::max(trend.peak_hwm_kib, std::max(s.vm_hwm_kib, s.vm_rss_kib));
    if (s.at_s < config.warmup_s) continue;
    if (rss.empty()) first_at_s = s.at_s;
    last_at_s = s.at_s;
    rss.push_back(s.vm_rss_kib);
  }
  if (rss.empty()) return trend;
  trend.first_rss_kib = rss.front();
  trend.last_rss_kib = rss.back();
  if (rss.size() < 8 || last_at_s - first_at_s < config.min_window_s) return trend;
  trend.evaluated = true;
  std::array<int64_t, 4> quarter{};
  for (std::size_t q = 0; q < 4; ++q) {
    auto begin = rss.begin() + static_cast<std::ptrdiff_t>(q * rss.size() / 4);
    auto end = rss.begin() + static_cast<std::ptrdiff_t>((q + 1) * rss.size() / 4);
    quarter[q] = median_of(std::vector<int64_t>(begin, end));
  }
  trend.growth_kib = quarter[3] - quarter[0];
  bool rising = quarter[1] > quarter[0] && quarter[2] > quarter[1] && quarter[3] > quarter[2];
  auto threshold = std::max(config.min_growth_kib,
                            static_cast<int64_t>(config.min_growth_fraction * static_cast<double>(quarter[0])));
  trend.growing = rising && trend.growth_kib > threshold && 2 * (quarter[3] - quarter[1]) > threshold;
  return trend;
}

}  // namespace fogbot::scenario
