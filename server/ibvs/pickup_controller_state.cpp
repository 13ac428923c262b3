// PickupController's snapshot (state()) and its restoration under another owner's configuration, and
// the time shift of a snapshot taken on another clock: the controller's part of a pickup checkpoint
// (docs/fleet.md, "The pickup checkpoint").
#include "server/ibvs/pickup_controller.hpp"

#include <algorithm>

namespace fogbot::server::ibvs {

PickupController::State PickupController::state() const {
  State state;
  state.phase = phase_;
  state.status = status_;
  state.counters = counters_;
  state.estimator = estimator_.state();
  state.law = law_.state();
  state.grasp = grasp_.state();
  state.search = search_.state();
  state.pending = pending_;
  state.pending_count = pending_count_;
  state.newest_arrived_capture_us = newest_arrived_capture_us_;
  state.start_us = start_us_;
  state.rtt_us = rtt_us_;
  state.locked_tag_id = locked_tag_id_;
  state.newest_frame_capture_us = newest_frame_capture_us_;
  state.lost_since_us = lost_since_us_;
  return state;
}

void PickupController::restore(const State& state) {
  estimator_.restore(state.estimator);
  law_.restore(state.law);
  grasp_.restore(state.grasp);
  search_.restore(state.search);
  counters_ = state.counters;
  pending_count_ = std::min(state.pending_count, pending_capacity);
  pending_ = state.pending;
  newest_arrived_capture_us_ = state.newest_arrived_capture_us;
  start_us_ = state.start_us;
  rtt_us_ = state.rtt_us;
  locked_tag_id_ = state.locked_tag_id;
  newest_frame_capture_us_ = state.newest_frame_capture_us;
  lost_since_us_ = state.lost_since_us;
  // The texts are pointers to static strings: taken from the codes, never from the snapshot.
  status_ = state.status;
  status_.target_size_px = config_.target_size_px;
  status_.last_failure = state.status.last_failure_code ? to_string(*state.status.last_failure_code) : "";
  set_phase(state.phase, state.status.reason_code);
}

void shift_times(PickupController::State& state, int64_t delta_us) {
  const auto shift = [delta_us](int64_t& t_us) {
    if (t_us != INT64_MIN) t_us += delta_us;
  };
  shift(state.newest_arrived_capture_us);
  shift(state.lost_since_us);
  state.start_us += delta_us;
  state.newest_frame_capture_us += delta_us;
  for (size_t i = 0; i < state.pending_count && i < PickupController::pending_capacity; ++i) {
    state.pending[i].capture_us += delta_us;
  }
  shift_times(state.estimator, delta_us);
  shift_times(state.grasp, delta_us);
  shift_times(state.search, delta_us);
}

}  // namespace fogbot::server::ibvs
