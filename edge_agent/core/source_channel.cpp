#include "edge_agent/core/source_channel.hpp"

#include <algorithm>
#include <cmath>

namespace fogbot::edge {
namespace {

bool finite_values(const DriveCommand& command) {
  return std::isfinite(command.linear_mps) && std::isfinite(command.yaw_rate_radps) &&
         std::isfinite(command.height_rate_mps) &&
         (!command.height_target_m.has_value() || std::isfinite(*command.height_target_m));
}

}  // namespace

const char* to_string(DriveVerdict verdict) {
  switch (verdict) {
    case DriveVerdict::accepted: return "accepted";
    case DriveVerdict::duplicated: return "duplicated";
    case DriveVerdict::reordered: return "reordered";
    case DriveVerdict::stale: return "stale";
    case DriveVerdict::fenced: return "fenced";
    case DriveVerdict::invalid: return "invalid";
  }
  return "unknown";
}

SourceChannel::SourceChannel(Source source, const EdgeConfig& config)
    : source_(source),
      config_(config),
      sequence_(config.adaptive.max_seq_gap),
      estimator_(config.adaptive, source) {
  config_.validate();
}

int64_t SourceChannel::current_window_us() const {
  return config_.mode == LivenessMode::fixed ? config_.fixed_window_us : estimator_.window_us();
}

int64_t SourceChannel::fixed_deadline_us(int64_t sent_us, int64_t arrival_us) const {
  const int64_t from_arrival = arrival_us + config_.fixed_window_us;
  // sent_us is at most max_future_us ahead of the arrival (checked on entry), so no overflow.
  return config_.fixed_from_send_time ? std::min(sent_us + config_.fixed_window_us, from_arrival) : from_arrival;
}

SourceChannel::DriveResult SourceChannel::on_drive(const DriveCommand& command, int64_t now_us,
                                                   bool blocked) {
  DriveResult result;
  ++received_;
  // Garbage never reaches the sequence tracker, so a wild seq cannot fence the real sender out.
  if (command.source != source_ || !finite_values(command) || command.ttl_ms == 0 ||
      command.sent_us > now_us + config_.max_future_us) {
    ++invalid_;
    result.verdict = DriveVerdict::invalid;
    return result;
  }
  // Written as comparisons against now_us - ttl (ttl <= 65.5 s) so a wild sent_us cannot overflow.
  const int64_t ttl_us = int64_t{command.ttl_ms} * 1000;
  const bool within_ttl = command.sent_us >= now_us - ttl_us;
  sequence_.set_max_burst(estimator_.longest_burst_slots());
  const SeqVerdict seq = sequence_.record(command.seq);
  if (sequence_.resolved_slots() != fed_slots_) {
    estimator_.on_resolved(sequence_.resolved_slots() - fed_slots_, sequence_.resolved_bursts() - fed_bursts_,
                           sequence_.resolved_burst_losses() - fed_burst_losses_);
    fed_slots_ = sequence_.resolved_slots();
    fed_bursts_ = sequence_.resolved_bursts();
    fed_burst_losses_ = sequence_.resolved_burst_losses();
  }
  if (seq != SeqVerdict::fresh && within_ttl) {
    estimator_.on_delay_only(command.sent_us, now_us);
  }
  if (seq == SeqVerdict::duplicated) {
    result.verdict = DriveVerdict::duplicated;
    return result;
  }
  if (seq == SeqVerdict::reordered) {
    result.verdict = DriveVerdict::reordered;
    return result;
  }
  if (!within_ttl) {
    ++stale_;
    result.verdict = DriveVerdict::stale;
    return result;
  }
  estimator_.on_packet(command.sent_us, now_us, has_fed_ ? command.seq - fed_seq_ : 0);
  has_fed_ = true;
  fed_seq_ = command.seq;
  if (blocked || (has_fence_ && command.sent_us <= fence_us_) ||
      (has_stop_ && command.seq <= stop_seq_)) {
    ++fenced_;
    result.verdict = DriveVerdict::fenced;
    return result;
  }
  // The heartbeat's window is checked at each tick; a packet arriving after the deadline but before
  // the tick still finds the switch expired, so the expiry is reported and the packet starts afresh.
  if (on_ && now_us >= deadline_us_) {
    on_ = false;
    result.expired = true;
  }
  result.verdict = DriveVerdict::accepted;
  latest_ = command;
  if (command.deadman) {
    result.switched_on = !on_;
    on_ = true;
    fresh_ = true;
    deadline_us_ = config_.mode == LivenessMode::fixed ? fixed_deadline_us(command.sent_us, now_us)
                                                       : estimator_.deadline_us(command.sent_us, now_us);
  } else {
    result.deadman_released = on_;
    on_ = false;
  }
  return result;
}

bool SourceChannel::on_stop(uint64_t seq) {
  if (has_stop_ && seq == stop_seq_) return false;                  // a redundant copy
  if (sequence_.has_newest() && seq < sequence_.newest()) return false;  // older than what runs
  sequence_.record(seq, /*count=*/false);
  has_stop_ = true;
  stop_seq_ = seq;
  on_ = false;
  return true;
}

void SourceChannel::restart_sequence() {
  lost_before_ += sequence_.lost();
  reordered_before_ += sequence_.reordered();
  duplicated_before_ += sequence_.duplicated();
  sequence_ = SequenceTracker(config_.adaptive.max_seq_gap);
  fed_slots_ = fed_bursts_ = fed_burst_losses_ = 0;
  has_fed_ = false;
  has_stop_ = false;
  on_ = false;
}

void SourceChannel::fence(int64_t time_us) {
  fence_us_ = has_fence_ ? std::max(fence_us_, time_us) : time_us;
  has_fence_ = true;
  on_ = false;
  fresh_ = false;
}

bool SourceChannel::expire(int64_t now_us) {
  if (on_ && now_us >= deadline_us_) {
    on_ = false;
    return true;
  }
  return false;
}

bool SourceChannel::take_fresh() {
  const bool fresh = fresh_;
  fresh_ = false;
  return fresh && on_;
}

SourceStatus SourceChannel::status() const {
  SourceStatus status;
  status.window_us = current_window_us();
  status.received = received_;
  status.lost = lost_before_ + sequence_.lost();
  status.reordered = reordered_before_ + sequence_.reordered();
  status.duplicated = duplicated_before_ + sequence_.duplicated();
  status.stale = stale_;
  status.fenced = fenced_;
  status.invalid = invalid_;
  status.period_us = static_cast<int64_t>(std::llround(estimator_.period_us()));
  status.spread_us = static_cast<int64_t>(std::llround(estimator_.model().spread_us));
  status.on = on_;
  return status;
}

}  // namespace fogbot::edge
