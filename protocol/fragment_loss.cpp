#include "protocol/fragment_loss.hpp"

#include <algorithm>
#include <stdexcept>

namespace fogbot::protocol {

void FragmentLossMeter::on_fragment(const FrameFragment& fragment) {
  const std::size_t total = static_cast<std::size_t>(fragment.count) + fragment.parity;
  if (fragment.index >= total || total > kMaxFecShards) return;  // the decoder refuses these anyway
  for (Seen& s : seen_) {
    if (!s.used || s.frame_id != fragment.frame_id) continue;
    if (!s.got[fragment.index]) {
      s.got[fragment.index] = true;
      ++received_;
    }
    return;
  }
  // A frame not remembered: counted only if it is newer than every frame seen (serial numbers), so
  // that a late fragment of a forgotten frame does not add its frame again.
  if (have_newest_ && static_cast<std::int32_t>(fragment.frame_id - newest_) <= 0) return;
  have_newest_ = true;
  newest_ = fragment.frame_id;
  Seen& s = seen_[next_];
  next_ = (next_ + 1) % kFrames;
  s.used = true;
  s.frame_id = fragment.frame_id;
  s.got.reset();
  s.got[fragment.index] = true;
  expected_ += static_cast<std::uint32_t>(total);
  ++received_;
}

void LossEstimateConfig::validate() const {
  if (!(memory >= 0.0 && memory < 1.0)) throw std::invalid_argument("loss estimate memory must be in [0, 1)");
  if (max_step == 0) throw std::invalid_argument("loss estimate max_step must be > 0");
}

FragmentLossEstimate::FragmentLossEstimate(const LossEstimateConfig& config) : config_(config) { config.validate(); }

void FragmentLossEstimate::on_feedback(const CameraFeedback& report) {
  ++reports_;
  // Differences of counts that wrap at 2^32. A count that went back wraps into a huge step.
  const std::uint32_t expected = report.fragments_expected - reference_.fragments_expected;
  const std::uint32_t received = report.fragments_received - reference_.fragments_received;
  if (!have_reference_ || expected > config_.max_step || received > config_.max_step) {
    if (have_reference_) ++restarts_;
    have_reference_ = true;
    reference_ = report;
    return;
  }
  reference_ = report;
  // Fragments in flight at a report are expected but not yet received; they arrive by a later one,
  // so one step can receive more than it expected. The sums stay right; loss() clamps.
  lost_ = lost_ * config_.memory + (static_cast<double>(expected) - static_cast<double>(received));
  expected_ = expected_ * config_.memory + static_cast<double>(expected);
}

double FragmentLossEstimate::loss() const {
  if (!(expected_ > 0)) return -1.0;
  return std::clamp(lost_ / expected_, 0.0, 1.0);
}

}  // namespace fogbot::protocol
