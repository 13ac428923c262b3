#pragma once
// Percentile summaries of a sample (latencies, run times, pickup times): the one definition that
// every report and benchmark uses. Pure: no clock, no I/O, no JSON (see percentiles_json.hpp).

#include <cstddef>
#include <span>

namespace fogbot::stats {

/// The nearest-rank percentile of an ascending, NaN-free sample of n values: the smallest value with
/// at least a fraction q of the sample at or below it, which is the value at 1-based rank
/// max(1, ceil(q n)). The result is always one of the samples (never interpolated): q = 0 gives the
/// minimum, q = 1 the maximum, and q = 0.5 of an even count the lower of the two middle values.
/// q is clamped to [0, 1]; a q n within rounding error of an integer counts as that integer (0.7 of
/// 10 values is rank 7, although 0.7 * 10 is 7.000000000000001 in doubles). 0 for an empty sample.
/// The caller sorts; nothing is copied.
double percentile_of_sorted(std::span<const double> sorted, double q);

/// percentile_of_sorted of a copy of `values` with NaN removed and sorted; 0 when no value is left.
double percentile(std::span<const double> values, double q);

/// Order statistics of a sample, all by the nearest-rank definition above; all zero when count is 0.
struct Percentiles {
  std::size_t count = 0;  ///< values that are not NaN
  double min = 0;
  double median = 0;  ///< q = 0.5
  double p90 = 0;
  double p95 = 0;
  double p99 = 0;
  double max = 0;
};

/// The Percentiles of `values`, NaN values ignored (a missing measurement is not a sample). Sorts one
/// copy of the sample.
Percentiles summarize(std::span<const double> values);

}  // namespace fogbot::stats
