#include "protocol/fragment_loss.hpp"

#include <algorithm>
#include <stdexcept>

namespace fogbot::protocol {
namespace {
// As the assembler: a frame this far behind the horizon means the sender restarted its count.
constexpr std::int32_t kRestartFrames = 1000;
std::int32_t serial_distance(std::uint32_t a, std::uint32_t b) { return static_cast<std::int32_t>(a - b); }
}  // namespace

void FragmentLossMeter::on_fragment(const FrameFragment& fragment) {
  const std::size_t total = static_cast<std::size_t>(fragment.count) + fragment.parity;
  if (fragment.count == 0 || fragment.index >= total || total > kMaxFecShards) return;  // refused by the decoder too
  for (Waiting& w : waiting_) {
    if (!w.used || w.frame_id != fragment.frame_id) continue;
    if (fragment.index < w.total) w.got[fragment.index] = true;  // a duplicate sets it again
    return;
  }
  if (have_horizon_ && serial_distance(fragment.frame_id, horizon_) <= -kRestartFrames) {
    have_horizon_ = false;  // the sender counts from the start again: what waits is of the old count
    for (Waiting& w : waiting_) w.used = false;
  }
  if (have_horizon_ && serial_distance(fragment.frame_id, horizon_) < 0) return;  // settled already
  // A new frame takes a free place, else settles the oldest waiting one.
  Waiting* place = nullptr;
  for (Waiting& w : waiting_) {
    if (!w.used) {
      place = &w;
      break;
    }
    if (place == nullptr || serial_distance(w.frame_id, place->frame_id) < 0) place = &w;
  }
  if (place->used) {
    if (serial_distance(fragment.frame_id, place->frame_id) < 0) return;  // older than all it waits for
    settle(*place);
  }
  place->used = true;
  place->frame_id = fragment.frame_id;
  place->total = static_cast<std::uint16_t>(total);
  place->got.reset();
  place->got[fragment.index] = true;
}

void FragmentLossMeter::settle(Waiting& frame) {
  std::uint32_t lost = 0, runs = 0;
  bool in_run = false;
  for (std::size_t i = 0; i < frame.total; ++i) {  // fragments leave in index order
    const bool missing = !frame.got[i];
    lost += missing ? 1 : 0;
    runs += missing && !in_run ? 1 : 0;
    in_run = missing;
  }
  counts_.fragments_expected += frame.total;
  counts_.fragments_lost += lost;
  counts_.loss_runs += runs;
  frame.used = false;
  const std::uint32_t next = frame.frame_id + 1;
  if (!have_horizon_ || serial_distance(next, horizon_) > 0) horizon_ = next;
  have_horizon_ = true;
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
  const std::uint32_t lost = report.fragments_lost - reference_.fragments_lost;
  const std::uint32_t runs = report.loss_runs - reference_.loss_runs;
  if (!have_reference_ || expected > config_.max_step || lost > expected || runs > lost) {
    if (have_reference_) ++restarts_;
    have_reference_ = true;
    reference_ = report;
    return;
  }
  reference_ = report;
  expected_ = expected_ * config_.memory + static_cast<double>(expected);
  lost_ = lost_ * config_.memory + static_cast<double>(lost);
  runs_ = runs_ * config_.memory + static_cast<double>(runs);
}

double FragmentLossEstimate::loss() const {
  if (!(expected_ > 0)) return -1.0;
  return std::clamp(lost_ / expected_, 0.0, 1.0);
}

double FragmentLossEstimate::mean_burst() const {
  if (!(runs_ > 0)) return -1.0;
  return std::max(1.0, lost_ / runs_);
}

}  // namespace fogbot::protocol
