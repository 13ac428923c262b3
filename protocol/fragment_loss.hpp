#pragma once
// How many camera fragments a link loses. The receiver counts, per frame it has seen, the fragments
// the frame was sent with and the ones that arrived (FragmentLossMeter); it reports both counts,
// cumulative, to the sender (CameraFeedback), which smooths the loss between successive reports
// (FragmentLossEstimate) and chooses its parity from it (protocol/fec_policy.hpp). Pure.
#include <array>
#include <bitset>
#include <cstdint>

#include "protocol/frame_fec.hpp"
#include "protocol/messages.hpp"

namespace fogbot::protocol {

/// The receiver's counts. Bounded: it remembers the last kFrames frames; a fragment of an older one
/// is not counted at all (neither expected nor received), nor is a duplicate.
class FragmentLossMeter {
 public:
  static constexpr std::size_t kFrames = 32;

  /// A fragment that decoded (before the assembler judges it: late and outdated ones count as received).
  void on_fragment(const FrameFragment& fragment);
  /// The cumulative counts, as sent to the edge.
  [[nodiscard]] CameraFeedback feedback() const { return CameraFeedback{expected_, received_}; }

 private:
  struct Seen {
    bool used = false;
    std::uint32_t frame_id = 0;
    std::bitset<kMaxFecShards> got;
  };
  std::array<Seen, kFrames> seen_{};
  std::size_t next_ = 0;  // the slot a new frame takes (the oldest)
  bool have_newest_ = false;
  std::uint32_t newest_ = 0;
  std::uint32_t expected_ = 0, received_ = 0;  // wrap at 2^32, as on the wire
};

struct LossEstimateConfig {
  /// The weight the past keeps at each report: 0.9 at 4 reports a second forgets with a time
  /// constant of about 2.5 s, a few hundred fragments at 15 Hz.
  double memory = 0.9;
  /// A step larger than this between two reports is taken as the receiver's counts starting over
  /// (a restarted server or another relay node), not as traffic.
  std::uint32_t max_step = 1'000'000;
  void validate() const;  // throws std::invalid_argument
};

/// The sender's smoothed fragment loss, from the receiver's cumulative reports.
class FragmentLossEstimate {
 public:
  explicit FragmentLossEstimate(const LossEstimateConfig& config = {});  // throws std::invalid_argument

  /// One report. The first (and one after the counts started over) only sets the reference.
  void on_feedback(const CameraFeedback& report);
  /// The smoothed loss fraction in [0, 1], or a negative value before any traffic was reported.
  [[nodiscard]] double loss() const;
  [[nodiscard]] std::uint64_t reports() const { return reports_; }
  [[nodiscard]] std::uint64_t restarts() const { return restarts_; }

 private:
  LossEstimateConfig config_;
  bool have_reference_ = false;
  CameraFeedback reference_;
  double lost_ = 0, expected_ = 0;  // decayed sums
  std::uint64_t reports_ = 0, restarts_ = 0;
};

}  // namespace fogbot::protocol
