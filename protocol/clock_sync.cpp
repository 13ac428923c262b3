#include "protocol/clock_sync.hpp"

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
  return true;
}

ClockSync::Sample ClockSync::best() const {
  Sample best{};
  for (std::size_t i = 0; i < count_; ++i) {
    if (i == 0 || samples_[i].rtt_us < best.rtt_us) best = samples_[i];
  }
  return best;
}

}  // namespace fogbot::protocol
