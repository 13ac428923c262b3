#pragma once
// The camera stream's fragments wait here for their turn on the link, so that the datagrams that
// matter more (telemetry, pongs, events, which the sender sends at once) never queue behind a whole
// frame at a slow link's bottleneck. A token bucket releases fragments at the rate the link carries
// (RateController, protocol/stream_rate.hpp), a couple of fragments at most in one burst. At most
// two frames wait: the one being sent, and the next; a newer frame replaces a next one that has
// not begun (newest frame wins: at a low rate the frame rate drops, the queue does not grow). Pure:
// callers pass every time in.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "protocol/messages.hpp"
#include "protocol/stream_rate.hpp"

namespace fogbot::protocol {

struct PacerConfig {
  double rate_kbps = 500;  ///< 0: no pacing (every fragment leaves at the next release)
  /// The bucket holds this long of the rate, and at least one datagram: a burst keeps a datagram of
  /// control waiting at the bottleneck for about this long at most.
  std::int64_t burst_us = 10'000;
  void validate() const;  ///< throws std::invalid_argument
};

struct PacerCounts {
  std::uint64_t frames_queued = 0, frames_replaced = 0, fragments_sent = 0, bytes_sent = 0;
};

class VideoPacer {
 public:
  explicit VideoPacer(const PacerConfig& config = {});  // throws std::invalid_argument
  void set_rate_kbps(double rate_kbps);
  [[nodiscard]] double rate_kbps() const { return rate_kbps_; }

  /// One frame's fragments, in the order they are to leave (copied; their data may go after the call).
  void add_frame(std::span<const FrameFragment> fragments);
  /// Hands send(const FrameFragment&) the fragments whose turn has come by now_us.
  template <typename Send>
  void release(std::int64_t now_us, Send&& send) {
    refill(now_us);
    while (current_ && (rate_kbps_ <= 0 || tokens_ >= 0)) {
      const FrameFragment& f = current_->fragments[current_->next];
      const std::size_t bytes = fragment_wire_bytes(f);
      send(f);
      tokens_ -= static_cast<double>(bytes);
      ++counts_.fragments_sent;
      counts_.bytes_sent += bytes;
      if (++current_->next == current_->fragments.size()) advance();
    }
  }
  /// Bytes waiting (with their overhead).
  [[nodiscard]] std::size_t queued_bytes() const;
  [[nodiscard]] const PacerCounts& counts() const { return counts_; }

 private:
  struct Frame {
    std::vector<std::uint8_t> storage;  // every fragment's data, back to back
    std::vector<FrameFragment> fragments;
    std::size_t next = 0;
  };
  void refill(std::int64_t now_us);
  [[nodiscard]] double burst_bytes() const;
  void advance();

  PacerConfig config_;
  double rate_kbps_;
  double tokens_ = 0;
  std::optional<std::int64_t> last_us_;
  std::optional<Frame> current_, next_;
  PacerCounts counts_;
};

}  // namespace fogbot::protocol
