#include "protocol/replay_window.hpp"

namespace fogbot::protocol {

Reject ReplayWindow::check(std::uint64_t seq) const {
  if (!started_ || seq > highest_) return Reject::none;
  const std::uint64_t behind = highest_ - seq;
  if (behind >= kWidth) return Reject::too_old;
  return (bitmap_ >> behind) & 1u ? Reject::replay : Reject::none;
}

Reject ReplayWindow::accept(std::uint64_t seq) {
  const Reject verdict = check(seq);
  if (verdict != Reject::none) return verdict;
  if (!started_) {
    started_ = true;
    highest_ = seq;
    bitmap_ = 1;
  } else if (seq > highest_) {
    const std::uint64_t shift = seq - highest_;
    bitmap_ = shift >= kWidth ? 1 : (bitmap_ << shift) | 1u;
    highest_ = seq;
  } else {
    bitmap_ |= std::uint64_t{1} << (highest_ - seq);
  }
  return Reject::none;
}

}  // namespace fogbot::protocol
