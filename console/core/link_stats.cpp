#include "console/core/link_stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fogbot::console {

const char* to_string(LinkHealth health) {
  switch (health) {
    case LinkHealth::unknown: return "unknown";
    case LinkHealth::good: return "good";
    case LinkHealth::degraded: return "degraded";
    case LinkHealth::lost: return "lost";
  }
  return "?";
}

void LinkStatsConfig::validate() const {
  if (rtt_window == 0 || rtt_window > 65536) {
    throw std::invalid_argument("LinkStatsConfig: rtt_window must be in [1, 65536]");
  }
  if (sequence_window < 2 || sequence_window > 65536) {
    throw std::invalid_argument("LinkStatsConfig: sequence_window must be in [2, 65536]");
  }
  if (!(degraded_loss > 0 && degraded_loss < 1)) {
    throw std::invalid_argument("LinkStatsConfig: degraded_loss must be in (0, 1)");
  }
  if (degraded_rtt_us <= 0 || degraded_silence_us <= 0 || lost_silence_us <= degraded_silence_us) {
    throw std::invalid_argument(
        "LinkStatsConfig: thresholds must be positive and lost_silence_us > degraded_silence_us");
  }
}

LinkStats::LinkStats(LinkStatsConfig config) : config_(config) {
  config_.validate();
  rtt_ring_.assign(config_.rtt_window, 0);
  seen_.assign(config_.sequence_window, false);
}

void LinkStats::on_rtt(std::int64_t rtt_us) {
  if (rtt_us < 0) return;
  rtt_ring_[rtt_next_] = rtt_us;
  rtt_next_ = (rtt_next_ + 1) % rtt_ring_.size();
  rtt_count_ = std::min(rtt_count_ + 1, rtt_ring_.size());
  if (have_prev_rtt_) {
    const double d = std::fabs(static_cast<double>(rtt_us - prev_rtt_us_));
    jitter_us_ += (d - jitter_us_) / 16.0;
  }
  have_prev_rtt_ = true;
  prev_rtt_us_ = rtt_us;
}

void LinkStats::on_datagram(std::int64_t now_us) {
  have_rx_ = true;
  last_rx_us_ = std::max(last_rx_us_, now_us);
}

void LinkStats::on_sequence(std::uint64_t seq, std::int64_t now_us) {
  on_datagram(now_us);
  const std::uint64_t window = config_.sequence_window;
  const auto slot = [&](std::uint64_t s) { return static_cast<std::size_t>(s % window); };
  if (!have_seq_) {
    have_seq_ = true;
    first_seq_ = highest_seq_ = seq;
    seen_[slot(seq)] = true;
    ++received_;
    return;
  }
  if (seq > highest_seq_) {
    // Slots between the old highest and seq become open gaps (bounded by the window).
    const std::uint64_t gap = std::min<std::uint64_t>(seq - highest_seq_ - 1, window);
    for (std::uint64_t i = 0; i < gap; ++i) seen_[slot(seq - 1 - i)] = false;
    highest_seq_ = seq;
    seen_[slot(seq)] = true;
    ++received_;
    return;
  }
  if (highest_seq_ - seq >= window || seq < first_seq_) {
    ++late_;
    return;
  }
  if (seen_[slot(seq)]) {
    ++duplicated_;
    return;
  }
  seen_[slot(seq)] = true;
  ++reordered_;
  ++received_;
}

LinkHealth LinkStats::health(std::int64_t now_us) const { return snapshot(now_us).health; }

LinkSnapshot LinkStats::snapshot(std::int64_t now_us) const {
  LinkSnapshot s;
  s.rtt_samples = rtt_count_;
  if (rtt_count_ > 0) {
    std::vector<std::int64_t> sorted(rtt_ring_.begin(),
                                     rtt_ring_.begin() + static_cast<std::ptrdiff_t>(rtt_count_));
    std::sort(sorted.begin(), sorted.end());
    const std::size_t n = sorted.size();
    const double median = n % 2 == 1 ? static_cast<double>(sorted[n / 2])
                                     : 0.5 * static_cast<double>(sorted[n / 2 - 1] + sorted[n / 2]);
    // Nearest-rank p99: the smallest sample with at least 99 % of samples at or below it.
    const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(n)));
    s.rtt_median_ms = median / 1000.0;
    s.rtt_p99_ms = static_cast<double>(sorted[std::max<std::size_t>(rank, 1) - 1]) / 1000.0;
  }
  s.jitter_ms = jitter_us_ / 1000.0;
  s.received = received_;
  s.reordered = reordered_;
  s.duplicated = duplicated_;
  s.late = late_;
  if (have_seq_) {
    const std::uint64_t span =
        std::min<std::uint64_t>(highest_seq_ - first_seq_ + 1, config_.sequence_window);
    std::uint64_t missing = 0;
    for (std::uint64_t i = 0; i < span; ++i) {
      if (!seen_[static_cast<std::size_t>((highest_seq_ - i) % config_.sequence_window)]) ++missing;
    }
    s.lost = missing;
    s.loss = static_cast<double>(missing) / static_cast<double>(span);
  }
  if (have_rx_) s.silence_ms = static_cast<double>(now_us - last_rx_us_) / 1000.0;
  if (!have_rx_) {
    s.health = LinkHealth::unknown;
  } else if (now_us - last_rx_us_ >= config_.lost_silence_us) {
    s.health = LinkHealth::lost;
  } else if (now_us - last_rx_us_ >= config_.degraded_silence_us || s.loss > config_.degraded_loss ||
             (s.rtt_samples > 0 &&
              s.rtt_p99_ms * 1000.0 > static_cast<double>(config_.degraded_rtt_us))) {
    s.health = LinkHealth::degraded;
  } else {
    s.health = LinkHealth::good;
  }
  return s;
}

}  // namespace fogbot::console
