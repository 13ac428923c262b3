#include "server/checkpoint/controller_layout.hpp"

#include <cstdint>

#include "server/checkpoint/unit_layout.hpp"

namespace fogbot::server::checkpoint {
namespace {

using ibvs::PickupController;

// The status without its phase (the controller's, written once), target size (the configuration's)
// and texts (re-derived from the codes).
template <class Io>
void status(Io& io, Ref<Io, ibvs::PickupStatus> s) {
  io.integer("status.tag_id", s.tag_id, INT32_MIN, INT32_MAX);
  io.finite("status.size_px", s.size_px);
  io.finite("status.error_x_px", s.error_x_px);
  io.finite("status.error_y_px", s.error_y_px);
  io.finite("status.error_size_px", s.error_size_px);
  io.finite("status.centre_x_px", s.centre_x_px);
  io.finite("status.centre_y_px", s.centre_y_px);
  io.finite("status.lambda_used", s.lambda_used);
  io.finite("status.delay_s", s.delay_s);
  io.finite("status.elapsed_s", s.elapsed_s);
  io.finite("status.target_speed_mps", s.target_speed_mps);
  io.enumeration("status.reason_code", s.reason_code, ibvs::kLastReason);
  if (presence(io, "status.has_last_failure", s.last_failure_code)) {
    io.enumeration("status.last_failure_code", *s.last_failure_code, ibvs::kLastReason);
  }
  io.integer("status.retries", s.retries, 0, kMaxCount);
  if constexpr (Io::reading) {
    s.reason = to_string(s.reason_code);
    s.last_failure = s.last_failure_code ? to_string(*s.last_failure_code) : "";
  }
}

template <class Io>
void counters(Io& io, Ref<Io, ibvs::PickupCounters> c) {
  io.unsigned64("counters.features_accepted", c.features_accepted);
  io.unsigned64("counters.features_not_visible", c.features_not_visible);
  io.unsigned64("counters.features_other_tag", c.features_other_tag);
  io.unsigned64("counters.features_invalid", c.features_invalid);
  io.unsigned64("counters.features_out_of_order", c.features_out_of_order);
  io.unsigned64("counters.features_dropped_full", c.features_dropped_full);
  io.unsigned64("counters.motion_rejected", c.motion_rejected);
  io.unsigned64("counters.pose_not_covered", c.pose_not_covered);
  io.unsigned64("counters.grasp_results_unexpected", c.grasp_results_unexpected);
  io.unsigned64("counters.steps", c.steps);
}

template <class Io>
void controller(Io& io, Ref<Io, PickupController::State> s) {
  io.enumeration("controller.phase", s.phase, ibvs::kLastPhase);
  status(io, s.status);
  if constexpr (Io::reading) s.status.phase = s.phase;
  counters(io, s.counters);
  layout(io, s.estimator);
  io.integer("law.dwell_count", s.law.dwell_count, 0, kMaxCount);
  layout(io, s.grasp);
  layout(io, s.search);
  io.count("controller.pending_count", s.pending_count, PickupController::pending_capacity);
  // Bounded by the capacity too: a writer given a larger count fails without reading past the array.
  for (std::size_t i = 0; i < s.pending_count && i < PickupController::pending_capacity; ++i) layout(io, s.pending[i]);
  io.time_or_none("controller.newest_arrived_capture_us", s.newest_arrived_capture_us);
  io.time("controller.start_us", s.start_us);
  io.duration("controller.rtt_us", s.rtt_us);
  io.integer("controller.locked_tag_id", s.locked_tag_id, INT32_MIN, INT32_MAX);
  io.time("controller.newest_frame_capture_us", s.newest_frame_capture_us);
  io.time_or_none("controller.lost_since_us", s.lost_since_us);
}

}  // namespace

void layout(CheckpointWriter& out, const PickupController::State& s) { controller(out, s); }
void layout(CheckpointReader& in, PickupController::State& s) { controller(in, s); }

}  // namespace fogbot::server::checkpoint
