#include "common/percentiles.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace fogbot::stats {
namespace {

std::vector<double> sorted_without_nan(std::span<const double> values) {
  std::vector<double> sorted;
  sorted.reserve(values.size());
  for (const double v : values) {
    if (!std::isnan(v)) sorted.push_back(v);
  }
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

}  // namespace

double percentile_of_sorted(std::span<const double> sorted, double q) {
  if (sorted.empty()) return 0;
  const double n = static_cast<double>(sorted.size());
  const double exact = std::clamp(q, 0.0, 1.0) * n;
  // q n is rarely exact in doubles (0.7 * 10 = 7.000000000000001); a near-integer is that integer,
  // so that ceil does not move the rank up by one.
  const double nearest = std::round(exact);
  const double rank = std::abs(exact - nearest) <= 1e-9 * std::max(1.0, exact) ? nearest : std::ceil(exact);
  const auto index = static_cast<std::size_t>(std::max(1.0, rank)) - 1;
  return sorted[std::min(index, sorted.size() - 1)];
}

double percentile(std::span<const double> values, double q) {
  return percentile_of_sorted(sorted_without_nan(values), q);
}

Percentiles summarize(std::span<const double> values) {
  const std::vector<double> sorted = sorted_without_nan(values);
  Percentiles p;
  p.count = sorted.size();
  if (sorted.empty()) return p;
  p.min = sorted.front();
  p.median = percentile_of_sorted(sorted, 0.50);
  p.p90 = percentile_of_sorted(sorted, 0.90);
  p.p95 = percentile_of_sorted(sorted, 0.95);
  p.p99 = percentile_of_sorted(sorted, 0.99);
  p.max = sorted.back();
  return p;
}

}  // namespace fogbot::stats
