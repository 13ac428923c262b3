#pragma once
// How many camera fragments a link loses, and in what bursts. The receiver settles each frame once
// it stops waiting for it and counts the fragments the frame was sent with, the ones lost, and the
// runs of consecutive lost ones (FragmentLossMeter); it reports the counts, cumulative, to the sender
// (CameraFeedback), which smooths them between successive reports (FragmentLossEstimate) and chooses
// its parity from the loss and the mean burst (protocol/fec_policy.hpp). Pure.
#include <array>
#include <bitset>
#include <cstdint>

#include "protocol/frame_fec.hpp"
#include "protocol/messages.hpp"

namespace fogbot::protocol {

/// The receiver's counts. Bounded: it waits for the last kFrames frames; a new frame settles the
/// oldest, and a fragment of a frame already settled, or a duplicate, is not counted. A frame of
/// which nothing arrived is never seen, so never counted.
class FragmentLossMeter {
 public:
  static constexpr std::size_t kFrames = 16;  // about 1 s at 15 Hz: more than the jitter spreads a frame

  /// A fragment that decoded (before the assembler judges it: late ones count as arrived).
  void on_fragment(const FrameFragment& fragment);
  /// The cumulative counts, as sent to the edge.
  [[nodiscard]] const CameraFeedback& feedback() const { return counts_; }

 private:
  struct Waiting {
    bool used = false;
    std::uint32_t frame_id = 0;
    std::uint16_t total = 0;  // data and parity fragments
    std::bitset<kMaxFecShards> got;
  };
  void settle(Waiting& frame);

  std::array<Waiting, kFrames> waiting_{};
  bool have_horizon_ = false;
  std::uint32_t horizon_ = 0;  // frames before this id are settled
  CameraFeedback counts_;      // wrap at 2^32, as on the wire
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

/// The sender's smoothed fragment loss and mean loss burst, from the receiver's cumulative reports.
class FragmentLossEstimate {
 public:
  explicit FragmentLossEstimate(const LossEstimateConfig& config = {});  // throws std::invalid_argument

  /// One report. The first (and one after the counts started over or stepped impossibly: more lost
  /// than expected, more runs than lost) only sets the reference.
  void on_feedback(const CameraFeedback& report);
  /// The smoothed loss fraction in [0, 1], or a negative value before any traffic was reported.
  [[nodiscard]] double loss() const;
  /// Lost fragments per run of consecutive losses (>= 1), or a negative value before any loss.
  [[nodiscard]] double mean_burst() const;
  [[nodiscard]] std::uint64_t reports() const { return reports_; }
  [[nodiscard]] std::uint64_t restarts() const { return restarts_; }

 private:
  LossEstimateConfig config_;
  bool have_reference_ = false;
  CameraFeedback reference_;
  double expected_ = 0, lost_ = 0, runs_ = 0;  // decayed sums
  std::uint64_t reports_ = 0, restarts_ = 0;
};

}  // namespace fogbot::protocol
