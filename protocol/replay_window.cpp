#include "protocol/replay_window.hpp"

namespace fogbot::protocol {

Reject ReplayWindow::check(std::uint64_t seq) const {
  if (!started_ || seq > highest_) return Reject::none;
  const std::uint64_t behind = highest_ - seq;
  if (behind >= kWidth) return Reject::too_old;
  return bitmap_[behind] ? Reject::replay : Reject::none;
}

Reject ReplayWindow::accept(std::uint64_t seq) {
  const Reject verdict = check(seq);
  if (verdict != Reject::none) return verdict;
  if (!started_) {
    started_ = true;
    highest_ = seq;
    bitmap_.reset();
    bitmap_.set(0);
  } else if (seq > highest_) {
    const std::uint64_t shift = seq - highest_;
    if (shift >= kWidth) {
      bitmap_.reset();
    } else {
      bitmap_ <<= shift;
    }
    bitmap_.set(0);
    highest_ = seq;
  } else {
    bitmap_.set(highest_ - seq);
  }
  return Reject::none;
}

}  // namespace fogbot::protocol
