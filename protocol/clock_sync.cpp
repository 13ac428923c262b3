#include "protocol/clock_sync.hpp"

#include <algorithm>
#include <cstdlib>

namespace fogbot::protocol {

bool ClockSync::add(std::int64_t t0_us, std::int64_t t1_us, std::int64_t t2_us, std::int64_t t3_us) {
  const std::int64_t rtt = (t3_us - t0_us) - (t2_us - t1_us);
  if (rtt < 0 || t2_us < t1_us) return false;
  const std::int64_t offset = ((t1_us - t0_us) + (t2_us - t3_us)) / 2;
  samples_[next_] = Sample{rtt, offset};
  next_ = (next_ + 1) % kSamples;
  if (count_ < kSamples) ++count_;
  if (srtt_us_ == 0 && rttvar_us_ == 0) {
    srtt_us_ = rtt;
    rttvar_us_ = rtt / 2;
  } else {  // RFC 6298: alpha = 1/8, beta = 1/4
    rttvar_us_ = (3 * rttvar_us_ + std::llabs(srtt_us_ - rtt)) / 4;
    srtt_us_ = (7 * srtt_us_ + rtt) / 8;
  }
  last_rtt_us_ = rtt;
  estimate();
  return true;
}

void ClockSync::estimate() {
  std::array<Sample, kSamples> sorted{};
  std::copy_n(samples_.begin(), count_, sorted.begin());
  const auto end = sorted.begin() + static_cast<std::ptrdiff_t>(count_);
  std::sort(sorted.begin(), end, [](const Sample& a, const Sample& b) { return a.rtt_us < b.rtt_us; });
  min_rtt_us_ = sorted[0].rtt_us;
  // The faster half (one sample of one, one of two, two of three or four, ...), by offset.
  const std::size_t faster = (count_ + 1) / 2;
  std::array<std::int64_t, kSamples> offsets{};
  for (std::size_t i = 0; i < faster; ++i) offsets[i] = sorted[i].offset_us;
  std::sort(offsets.begin(), offsets.begin() + static_cast<std::ptrdiff_t>(faster));
  offset_us_ = faster % 2 == 1 ? offsets[faster / 2] : (offsets[faster / 2 - 1] + offsets[faster / 2]) / 2;
}

}  // namespace fogbot::protocol
