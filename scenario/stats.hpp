#pragma once
// Small statistics for the scenario reports: percentiles of latencies (fogbot::stats, nearest rank,
// NaN ignored) and the trend of a process's resident memory. Pure.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/percentiles.hpp"

namespace fogbot::scenario {

using stats::Percentiles;
using stats::summarize;

/// One reading of /proc/PID/status.
struct MemorySample {
  double at_s = 0;       ///< seconds since the process started
  int64_t vm_rss_kib = 0;
  int64_t vm_hwm_kib = 0;
};

/// Whether resident memory keeps growing. Samples before warmup_s are ignored (start-up allocation).
/// The rest is cut in four quarters; memory "keeps growing" when the median of each quarter exceeds
/// the one before, the last quarter's median exceeds the first's by more than the threshold
/// max(min_growth_kib, min_growth_fraction * first quarter's median), and the last exceeds the
/// second's by more than half the threshold: the growth goes on in the second half. A one-time step
/// to the working set after the warm-up is not growth (a server whose detector came up late under
/// load stepped from 48 to 97 MiB in its first quarter, then crept by a few hundred KiB); any steady
/// rise over the threshold still is (its second half holds two thirds of it). Fewer than 8 samples
/// after the warm-up, or samples spanning less than min_window_s, are not judged (evaluated =
/// false): over a few seconds a process filling its working set looks like one that leaks (a relay
/// node killed 7 s after it began serving a pickup rose from 88 to 102 MiB, the level a serving node
/// holds).
struct MemoryTrend {
  bool evaluated = false;
  bool growing = false;
  int64_t first_rss_kib = 0;   ///< first sample after warm-up
  int64_t last_rss_kib = 0;    ///< last sample
  int64_t growth_kib = 0;      ///< last quarter's median - first quarter's median
  int64_t peak_hwm_kib = 0;    ///< largest VmHWM seen
};

struct MemoryTrendConfig {
  double warmup_s = 5.0;
  int64_t min_growth_kib = 4096;
  double min_growth_fraction = 0.10;
  double min_window_s = 15.0;
};

MemoryTrend analyze_memory(const std::vector<MemorySample>& samples, const MemoryTrendConfig& config = {});

}  // namespace fogbot::scenario
