#pragma once
// What the pickup controller is doing (Phase) and why (Reason), for the operator and the wire.
#include <cstdint>

namespace fogbot::server::ibvs {

/// The controller's phase. approach, align_height and grasp are the paper's phases 1, 2 and 3.
enum class Phase : uint8_t {
  idle,          // not started, or cancelled
  approach,      // phase 1: centre line and size
  align_height,  // phase 2: height (while still holding centre line and size)
  grasp,         // phase 3: committed, zero velocity, grasp requested, waiting for the robot's report
  done,          // the robot reported a successful grasp
  failed,        // retries exhausted or timed out
  lost,          // tag lost beyond the coast time: zero command, waiting for it to reappear
  back_off,      // retry: reversing before a new approach
};
inline constexpr Phase kLastPhase = Phase::back_off;  // for range checks of decoded values
const char* to_string(Phase phase);

/// Why the controller is doing what it does, for the operator.
enum class Reason : uint8_t {
  not_started,
  cancelled,
  waiting_for_tag,
  centring,          // phase 1 servoing
  aligning_height,   // phase 2 servoing
  dwelling,          // within tolerance, counting dwell steps
  target_moving,     // within tolerance but the target is not slow enough to commit
  coasting,          // tag not seen, servoing on the prediction
  lost_waiting,      // tag lost beyond coast_us: stopped
  searching,         // tag left the image by a side or came too close: turning / reversing to find it
  no_frames,         // no frame at all for too long: stopped
  grasp_requested,
  grasp_succeeded,
  grasp_failed,
  grasp_timeout,
  box_moved,         // the tag left the tolerance during the grasp (the paper's failure case)
  backing_off,
  retries_exhausted,
  pickup_timeout,
  bad_estimate,      // the predicted tag is at or behind the camera: stopped
  scanning,          // the tag was never seen: turning in place (and reversing) to find it
  tag_not_found,     // the scan for a tag never seen found nothing: the pickup failed
};
inline constexpr Reason kLastReason = Reason::tag_not_found;  // for range checks of decoded values
const char* to_string(Reason reason);

}  // namespace fogbot::server::ibvs
