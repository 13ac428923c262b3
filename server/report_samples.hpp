#pragma once
// Samples kept for a report's percentiles, bounded: a long run keeps its first kMaxReportSamples
// samples of each figure and no more.
#include <cstddef>
#include <vector>

namespace fogbot::server {

inline constexpr std::size_t kMaxReportSamples = 200'000;

class ReportSamples {
 public:
  void add(double sample) {
    if (values_.size() < kMaxReportSamples) values_.push_back(sample);
  }
  [[nodiscard]] const std::vector<double>& values() const { return values_; }

 private:
  std::vector<double> values_;
};

}  // namespace fogbot::server
