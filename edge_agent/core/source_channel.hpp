#pragma once
// One command source's liveness: the paper's heartbeat switch (on at the first live packet, off when
// no packet arrived within the window), with the window fixed or adapted, plus every reason a packet
// must not be applied: invalid, duplicated, reordered, stale (TTL), or fenced (sent before a stop,
// an e-stop release or the link's return). Only an accepted packet can switch the source on or
// extend its window, so no single lost, repeated, late or old packet starts or prolongs motion.

#include <cstdint>

#include "edge_agent/core/arrival_estimator.hpp"
#include "edge_agent/core/config.hpp"
#include "edge_agent/core/sequence_tracker.hpp"
#include "edge_agent/core/types.hpp"

namespace fogbot::edge {

/// What became of one drive packet.
enum class DriveVerdict : uint8_t { accepted, duplicated, reordered, stale, fenced, invalid };

/// "accepted", "duplicated", ...
const char* to_string(DriveVerdict verdict);

class SourceChannel {
 public:
  /// The result of on_drive(): the verdict and the switch transitions it caused.
  struct DriveResult {
    DriveVerdict verdict = DriveVerdict::invalid;
    bool expired = false;           ///< the window had already run out before this packet
    bool switched_on = false;       ///< an accepted deadman packet turned the switch on
    bool deadman_released = false;  ///< an accepted packet without deadman turned the switch off
  };

  /// Validates the configuration (throws std::invalid_argument).
  SourceChannel(Source source, const EdgeConfig& config);

  /// Handles one drive packet that arrived at now_us. When `blocked` (e-stop latched, link down) a
  /// packet that would be accepted is fenced instead; its timing still feeds the estimator.
  DriveResult on_drive(const DriveCommand& command, int64_t now_us, bool blocked);

  /// Handles one copy of an explicit stop. Returns true for the copy that acted (the first copy of a
  /// stop not older than the newest drive): the switch is off, and drives up to seq are fenced.
  bool on_stop(uint64_t seq);

  /// Refuses every later-arriving command sent at or before time_us, and switches the source off.
  void fence(int64_t time_us);

  /// Switches the source off without fencing (e-stop, link loss).
  void force_off() { on_ = false; }

  /// The commands come from another relay node from now on: the sequence state (newest seq, the
  /// last stop's seq) starts over, since the new node's pickup commands carry its own sequence, and
  /// the counts so far are kept for the status. The caller fences the source as well; commands of
  /// the old node can no longer arrive (the edge admits only its attached node's).
  void restart_sequence();

  /// Checks the window at a tick; returns true when it expired now (the switch turns off).
  bool expire(int64_t now_us);

  /// Whether an accepted packet arrived since the previous call.
  bool take_fresh();

  bool on() const { return on_; }
  Source source() const { return source_; }
  /// The latest accepted command (meaningful while on()).
  const DriveCommand& latest() const { return latest_; }
  int64_t deadline_us() const { return deadline_us_; }
  /// The adaptive window's estimator (read-only: the calibration bench reads its model).
  const ArrivalEstimator& estimator() const { return estimator_; }
  SourceStatus status() const;

 private:
  int64_t current_window_us() const;
  /// The fixed mode's deadline: fixed_window_us after the arrival, or after the send time when
  /// fixed_from_send_time (but never later than after the arrival).
  int64_t fixed_deadline_us(int64_t sent_us, int64_t arrival_us) const;

  Source source_;
  EdgeConfig config_;
  SequenceTracker sequence_;
  ArrivalEstimator estimator_;
  DriveCommand latest_{};
  bool on_ = false;
  bool fresh_ = false;
  int64_t deadline_us_ = 0;
  bool has_fence_ = false;
  int64_t fence_us_ = 0;
  bool has_stop_ = false;
  uint64_t stop_seq_ = 0;
  bool has_fed_ = false;
  uint64_t fed_seq_ = 0;
  uint64_t received_ = 0;
  uint64_t stale_ = 0;
  uint64_t fenced_ = 0;
  uint64_t invalid_ = 0;
  uint64_t fed_slots_ = 0;
  uint64_t fed_bursts_ = 0;
  uint64_t fed_burst_losses_ = 0;
  // Counts of the sequence trackers of earlier relay nodes.
  uint64_t lost_before_ = 0;
  uint64_t reordered_before_ = 0;
  uint64_t duplicated_before_ = 0;
};

}  // namespace fogbot::edge
