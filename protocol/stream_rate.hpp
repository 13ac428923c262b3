#pragma once
// How fast the camera stream may go: the receiver measures what arrives (bytes, and how far the
// stream's one-way delay has risen above its recent floor beyond the jitter: a queue building at
// the bottleneck) and reports it in camera_feedback (StreamRateMeter); the sender turns the reports
// into the rate it paces its fragments at (RateController) and the JPEG quality of its next frame
// (next_jpeg_quality). A delay-based controller in the manner of Google's congestion control
// (draft-ietf-rmcat-gcc: over-use of the delay gradient, then a multiplicative decrease to a share
// of the received rate, and a multiplicative increase while the delay stays flat), much simplified:
// one threshold on a queueing delay measured against the jitter instead of a Kalman-filtered
// gradient. Pure: callers pass every time in.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>

#include "protocol/messages.hpp"

namespace fogbot::protocol {

/// The bytes a camera fragment takes in its datagram: its data, the header, the fragment's fields
/// and the tag. Sender and receiver count a stream's bytes alike with it.
inline std::size_t fragment_wire_bytes(const FrameFragment& fragment) {
  return fragment.data.size() + kHeaderBytes + 30 + kTagBytes;
}

/// The receiver's side: per stream, on the network thread.
///
/// The queue it reports must not mistake jitter for a queue. A link's jitter (lte-bad: 60 ms per
/// datagram, independent) spreads every datagram's delay; a queue at the bottleneck lifts them all.
/// The meter compares like with like: each interval's median delay (whose expectation does not
/// depend on how many datagrams the interval holds, unlike its minimum: on lte-bad the lowest of 5
/// sits about 70 ms above the lowest of 100, so a lower rate read as a bigger queue and the rate
/// collapsed) against a baseline of the recent intervals' medians (the kBaseRank-th lowest). Both
/// carry the noise of a median of few samples, which the meter measures: the standard error
/// sqrt(pi/2) x spread / sqrt(count), the spread from the mean difference of the interval's delays
/// about their least-squares trend (a queue filling within the interval is a trend, not spread),
/// smoothed. The queue it reports is the one it is sure of: the interval's median less kConfidence
/// standard errors, above the baseline's medians plus kConfidence of theirs (0 when below). On a
/// link without jitter the noise is near 0 and this is the median's rise above its recent floor; on
/// lte-bad at 25 datagrams an interval (1 Mbit/s) a queue must reach about 60 ms to count over 25.
/// The jitter is taken as independent per datagram (netsim's); jitter shared by a burst would be
/// underestimated noise.
class StreamRateMeter {
 public:
  /// Intervals (one per report) the baseline is taken from: 40 of 250 ms, 10 s.
  static constexpr std::size_t kBaseIntervals = 40;
  /// The baseline is the 3rd lowest of them (of up to 8 the lowest, of 9 to 16 the 2nd lowest).
  static constexpr std::size_t kBaseRank = 3;
  /// Delays kept per interval (the first ones; 20 Mbit/s of 1.2 kB fragments is about 520).
  static constexpr std::size_t kIntervalSamples = 1024;
  /// Standard errors a queue must stand above the baseline's and the interval's noise.
  static constexpr double kConfidence = 2.0;

  /// A camera datagram of `bytes`, sent at `sent_us` on the sender's clock (its header time),
  /// arrived at `arrival_us` on ours. The clocks' offset cancels: only changes of the delay count.
  void on_datagram(std::size_t bytes, std::int64_t sent_us, std::int64_t arrival_us);
  /// The report at the end of an interval: the cumulative bytes, and the queue measured (above; the
  /// previous value when nothing arrived).
  [[nodiscard]] StreamRateReport report();
  /// The link's delay spread as measured (a normal's standard deviation from the mean difference of
  /// two delays of an interval about the interval's trend, smoothed over intervals), microseconds; 0
  /// before one.
  [[nodiscard]] double spread_us() const { return spread_us_; }

 private:
  std::uint32_t bytes_ = 0;
  std::array<std::int64_t, kIntervalSamples> sent_{}, delays_{};  // this interval's, as they came
  std::array<double, kIntervalSamples> residuals_{};
  std::size_t interval_count_ = 0;
  std::array<std::pair<double, std::size_t>, kBaseIntervals> medians_{};  // the intervals' median and count
  std::size_t filled_ = 0, next_ = 0;
  double spread_us_ = 0;
  bool have_spread_ = false;
  std::uint32_t last_delay_us_ = 0;
};

struct RateControlConfig {
  /// Before the reports. Higher starts (20 Mbit/s) left a 1 Mbit/s link a queue of 800 ms at the
  /// start, and the decrease that drained it cost the stream half its frames for seconds.
  double start_kbps = 1000;
  double min_kbps = 64;     ///< a few small frames a second still get through
  /// Far above what a 640x480 stream at 15 Hz needs (lte-bad with its parity: about 3 Mbit/s), so
  /// that where the link has room a frame leaves within the pacer's burst, as good as unpaced.
  double max_kbps = 20000;
  /// A queue longer than this at the bottleneck is over-use: commands' replies and the telemetry
  /// would wait behind it.
  std::int64_t overuse_delay_us = 25'000;
  /// Reports in a row over the delay before it counts: a jittery link (lte: 20 ms per datagram)
  /// shows one now and then without a queue; a queue stays.
  int overuse_reports = 2;
  /// On over-use: this share of the rate that arrived, less the share that drains the reported
  /// queue in about a second (a 300 ms queue: 0.85 - 0.3 of it).
  double decrease = 0.85;
  double increase = 1.05;      ///< per report without over-use, while the stream uses its rate
  /// The same until the first report of a queue of a quarter of overuse_delay_us (a start in the
  /// manner of TCP's slow start): from the start rate to the 3 Mbit/s of a 15 Hz stream in 5 reports
  /// rather than 23 (1.25 s, not 6), so that a link with room (lte, lte-bad) is not held below its
  /// stream for seconds. A capped link shows its queue within a report or two of the cap.
  double start_increase = 1.25;
  /// A stream sending below this share of its rate is limited by its frames, not the link: its
  /// rate does not grow (it would otherwise climb far above what was ever tried).
  double app_limited_share = 0.6;
  /// The pacer runs at this multiple of the rate while the last report showed no sign of a queue
  /// (under a quarter of overuse_delay_us) and the stream sent less than headroom_share of its rate
  /// (limited by its frames, not by the link): where the link has room a frame leaves nearly at
  /// once, as unpaced, instead of over 20 to 40 ms. On a capped link the stream uses most of its
  /// rate, and bursts above it would queue control behind them. 1: pace at the rate.
  double pacing_headroom = 1.0;
  /// Above where app_limited_share holds a stream limited by its frames (the rate stops growing
  /// once the stream sends under 0.6 of it, after a step of up to 1.25: 0.48 to 0.6), so that the
  /// headroom engages wherever the link has room; 0.5 left it off in some runs (satellite-ish).
  double headroom_share = 0.65;
  /// Until the first report of a sign of a queue (a quarter of overuse_delay_us), send unpaced
  /// (pacing_kbps() 0): every fragment of a frame at once, as with no rate control, so that where
  /// the link has room the stream is as fresh as unpaced from its first frame, instead of held
  /// below its need by the start rate for the second a slow start takes. A capped link shows its
  /// queue within two reports (the first only sets the meter's floor): by then it holds 500 ms of
  /// the stream's excess over the cap, which the decrease drains within about a second; the pongs
  /// behind it bias the sender's clock sync, so commands judged in that second look old (on a
  /// 1 Mbit/s cap their p99 +114 ms: docs/camera.md). Off by default for that.
  bool unpaced_start = false;
  void validate() const;  ///< throws std::invalid_argument naming the field
};

/// The sender's side: the pacing rate from the receiver's reports.
class RateController {
 public:
  explicit RateController(const RateControlConfig& config = {});  // throws std::invalid_argument

  /// One report, with the receiver's send time of it (its header time, the receiver's clock);
  /// `sent_kbps` is what the sender sent since the last report. A report without a rate tail changes
  /// nothing. Loss is not a signal here: a lossy radio link loses without a queue (lte-bad loses 10 %),
  /// and parity answers it (fec_policy.hpp); a queue that overflows has long shown its delay.
  void on_feedback(const CameraFeedback& report, std::int64_t receiver_time_us, double sent_kbps);
  [[nodiscard]] double target_kbps() const { return target_kbps_; }
  /// What the pacer should run at: the target, times pacing_headroom while no queue shows; 0 (no
  /// pacing) with unpaced_start until the first sign of a queue.
  [[nodiscard]] double pacing_kbps() const {
    if (config_.unpaced_start && starting_) return 0;
    return std::min(config_.max_kbps, target_kbps_ * (queue_free_ ? config_.pacing_headroom : 1.0));
  }
  /// No report has shown a sign of a queue yet (the start: start_increase, and unpaced_start).
  [[nodiscard]] bool starting() const { return starting_; }
  /// The rate the receiver saw between its last two reports; negative before two.
  [[nodiscard]] double received_kbps() const { return received_kbps_; }
  [[nodiscard]] std::uint32_t queue_delay_us() const { return queue_delay_us_; }
  [[nodiscard]] std::uint64_t decreases() const { return decreases_; }

 private:
  RateControlConfig config_;
  double target_kbps_;
  double received_kbps_ = -1;
  std::uint32_t queue_delay_us_ = 0;
  std::optional<std::pair<std::uint32_t, std::int64_t>> last_;  // bytes and receiver time of the last report
  int hold_ = 0;  // reports left before the rate may change again after a decrease
  int over_ = 0;  // reports in a row over the delay
  std::uint64_t decreases_ = 0;
  bool starting_ = true;  // no queue seen yet: start_increase
  bool queue_free_ = false;  // the last report showed no sign of a queue (none before one): pacing_headroom
};

struct QualityConfig {
  int min_quality = 20;
  int max_quality = 60;  ///< the stream's configured quality
  void validate() const;  ///< throws std::invalid_argument
};

/// The JPEG quality of the next frame: down by 10 when the last frame (of `quality`) took more than
/// 1.2 times its share of the rate (target / frame rate), up by 5 below 0.6 times, within the bounds.
int next_jpeg_quality(int quality, std::size_t last_frame_bytes, double target_kbps, double frame_rate_hz,
                      const QualityConfig& config);

}  // namespace fogbot::protocol
