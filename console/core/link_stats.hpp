#pragma once
// Link statistics the operator sees: RTT median and p99 over a bounded window of ping/pong
// samples, jitter (RFC 3550's smoothed |difference| of successive RTTs, gain 1/16), loss from
// sequence gaps of one stream over a bounded window (the console feeds it the ids of the pongs
// to its pings: round-trip loss), and a health verdict.
#include <cstdint>
#include <vector>

namespace fogbot::console {

enum class LinkHealth : std::uint8_t { unknown, good, degraded, lost };
const char* to_string(LinkHealth health);

struct LinkStatsConfig {
  std::size_t rtt_window = 256;           // RTT samples kept
  std::uint32_t sequence_window = 512;    // sequence numbers the loss is measured over
  double degraded_loss = 0.05;            // loss fraction above which the link is degraded
  std::int64_t degraded_rtt_us = 300'000; // p99 above which the link is degraded (teleop limit)
  std::int64_t degraded_silence_us = 300'000;  // nothing received for this long: degraded
  std::int64_t lost_silence_us = 1'000'000;    // nothing received for this long: lost
  void validate() const;
};

struct LinkSnapshot {
  std::size_t rtt_samples = 0;
  double rtt_median_ms = 0;
  double rtt_p99_ms = 0;
  double jitter_ms = 0;
  double loss = 0;  // fraction over the sequence window
  std::uint64_t received = 0;
  std::uint64_t lost = 0;        // gaps still open in the window
  std::uint64_t reordered = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t late = 0;        // older than the window
  double silence_ms = 0;         // since the last datagram (0 before the first)
  LinkHealth health = LinkHealth::unknown;
};

class LinkStats {
 public:
  explicit LinkStats(LinkStatsConfig config = {});

  void on_rtt(std::int64_t rtt_us);
  /// A datagram with this sequence number of one peer stream arrived at now_us.
  void on_sequence(std::uint64_t seq, std::int64_t now_us);
  /// Any datagram arrived (for the silence verdicts only).
  void on_datagram(std::int64_t now_us);
  [[nodiscard]] LinkSnapshot snapshot(std::int64_t now_us) const;
  [[nodiscard]] LinkHealth health(std::int64_t now_us) const;

 private:
  LinkStatsConfig config_;
  std::vector<std::int64_t> rtt_ring_;
  std::size_t rtt_next_ = 0;
  std::size_t rtt_count_ = 0;
  bool have_prev_rtt_ = false;
  std::int64_t prev_rtt_us_ = 0;
  double jitter_us_ = 0;

  std::vector<bool> seen_;  // ring indexed by seq % window
  bool have_seq_ = false;
  std::uint64_t first_seq_ = 0;
  std::uint64_t highest_seq_ = 0;
  std::uint64_t received_ = 0;
  std::uint64_t reordered_ = 0;
  std::uint64_t duplicated_ = 0;
  std::uint64_t late_ = 0;
  std::int64_t last_rx_us_ = 0;
  bool have_rx_ = false;
};

}  // namespace fogbot::console
