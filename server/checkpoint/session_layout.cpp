#include "server/checkpoint/session_layout.hpp"

#include <cstdint>

#include "server/checkpoint/controller_layout.hpp"

namespace fogbot::server::checkpoint {
namespace {

// The Arm id puts the request's number in the low 32 bits (PickupSession::send_arm).
constexpr std::uint64_t kMaxArmSeq = 0xFFFF'FFFFULL;

template <class Io>
void final_status(Io& io, Ref<Io, PickupFinalStatus> f) {
  io.enumeration("final.phase", f.status.phase, protocol::kLastPickupPhase);
  io.integer("final.tag_id", f.status.tag_id, INT32_MIN, INT32_MAX);
  io.unsigned64("final.pickup_id", f.status.pickup_id);
  io.finite("final.size_px", f.status.size_px);
  io.finite("final.target_size_px", f.status.target_size_px);
  io.finite("final.error_x_px", f.status.error_x_px);
  io.finite("final.error_y_px", f.status.error_y_px);
  io.finite("final.lambda_per_s", f.status.lambda_per_s);
  io.finite("final.elapsed_s", f.status.elapsed_s);
  io.finite("final.round_trip_ms", f.status.round_trip_ms);
  int retries = f.status.retries;
  io.integer("final.retries", retries, 0, UINT8_MAX);
  io.enumeration("final.reason", f.reason, ibvs::kLastReason);
  io.time("final.until_us", f.until_us);
  if constexpr (Io::reading) {
    f.status.retries = static_cast<std::uint8_t>(retries);
    f.status.reason = to_string(f.reason);
  }
}

template <class Io>
void session(Io& io, Ref<Io, PickupCheckpoint> s) {
  io.flag("session.active", s.active);
  io.time("session.started_us", s.started_us);
  io.enumeration("session.last_phase", s.last_phase, ibvs::kLastPhase);
  io.unsigned64("session.pickup_id", s.pickup_id);
  io.unsigned64("session.pickup_seq", s.pickup_seq);
  io.unsigned64("session.arm_seq", s.arm_seq, kMaxArmSeq);
  io.flag("session.grasp_sent", s.grasp_sent);
  io.flag("session.grasp_acted", s.grasp_acted);
  if (presence(io, "session.has_final_status", s.final_status)) final_status(io, *s.final_status);
  layout(io, s.controller);
}

}  // namespace

void layout(CheckpointWriter& out, const PickupCheckpoint& s) { session(out, s); }
void layout(CheckpointReader& in, PickupCheckpoint& s) { session(in, s); }

}  // namespace fogbot::server::checkpoint
