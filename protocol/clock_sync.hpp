#pragma once
// Round-trip time and clock offset to one peer from ping/pong exchanges (NTP's four timestamps).
// The offset estimate is the median offset of the recent samples with the smaller half of the round
// trips. Queueing only ever adds to a round trip, so the slower half is dropped (as NTP's clock filter
// prefers low-delay samples); but the single fastest sample, which an estimate from the minimum round
// trip alone takes, still carries the difference of the two directions' jitter, and its offset jumps
// whenever another sample becomes the fastest. With 150 +- 60 ms each way (netsim lte-bad) that
// estimate was off by 63 ms at p90 and jumped by up to 186 ms; the median of the faster half of 64
// samples is off by 17 ms at p90 and moves by at most 18 ms at a time
// (ClockSync.JitterUnderLteBadMovesTheOffsetLittle prints both). Pure: callers
// pass every time in.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace fogbot::protocol {

class ClockSync {
 public:
  /// 16 s of the 4 Hz pings: clocks drift apart by well under a millisecond in that time.
  static constexpr std::size_t kSamples = 64;

  /// t0: our ping send time, t1: peer's receive time, t2: peer's pong send time (peer clock),
  /// t3: our pong receive time. Samples with a negative round trip are ignored (returns false).
  bool add(std::int64_t t0_us, std::int64_t t1_us, std::int64_t t2_us, std::int64_t t3_us);

  [[nodiscard]] bool valid() const { return count_ > 0; }
  /// peer clock minus our clock, microseconds.
  [[nodiscard]] std::int64_t offset_us() const { return offset_us_; }
  /// Converts a time on the peer's clock to ours.
  [[nodiscard]] std::int64_t to_local(std::int64_t peer_time_us) const { return peer_time_us - offset_us(); }
  /// The latest round trip, and the smoothed round trip and variation of RFC 6298.
  [[nodiscard]] std::int64_t last_rtt_us() const { return last_rtt_us_; }
  [[nodiscard]] std::int64_t smoothed_rtt_us() const { return srtt_us_; }
  [[nodiscard]] std::int64_t rtt_variation_us() const { return rttvar_us_; }
  [[nodiscard]] std::int64_t min_rtt_us() const { return min_rtt_us_; }

 private:
  struct Sample {
    std::int64_t rtt_us = 0;
    std::int64_t offset_us = 0;
  };
  void estimate();  // offset_us_ and min_rtt_us_ from the samples

  std::array<Sample, kSamples> samples_{};
  std::size_t count_ = 0;
  std::size_t next_ = 0;
  std::int64_t offset_us_ = 0;
  std::int64_t min_rtt_us_ = 0;
  std::int64_t last_rtt_us_ = 0;
  std::int64_t srtt_us_ = 0;
  std::int64_t rttvar_us_ = 0;
};

}  // namespace fogbot::protocol
