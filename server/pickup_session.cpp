#include "server/pickup_session.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fogbot::server {
namespace {

using protocol::CommandSource;
using protocol::EventCode;

protocol::PickupPhase to_wire(ibvs::Phase phase) {
  switch (phase) {
    case ibvs::Phase::idle: return protocol::PickupPhase::idle;
    case ibvs::Phase::approach: return protocol::PickupPhase::approach;
    case ibvs::Phase::align_height: return protocol::PickupPhase::align_height;
    case ibvs::Phase::grasp: return protocol::PickupPhase::grasp;
    case ibvs::Phase::done: return protocol::PickupPhase::done;
    case ibvs::Phase::failed: return protocol::PickupPhase::failed;
    case ibvs::Phase::lost: return protocol::PickupPhase::lost;
    case ibvs::Phase::back_off: return protocol::PickupPhase::back_off;
  }
  return protocol::PickupPhase::idle;
}

// The operator's text for a reason: the code's text, with the time searched for a tag not found ("no
// tag found after 31 s", from the pickup's start).
std::string reason_text(ibvs::Reason reason, double elapsed_s) {
  if (reason == ibvs::Reason::tag_not_found && std::isfinite(elapsed_s)) {
    return std::string(ibvs::to_string(reason)) + " after " + std::to_string(std::lround(elapsed_s)) + " s";
  }
  return ibvs::to_string(reason);
}

protocol::PickupStatus to_wire(const ibvs::PickupStatus& st, std::uint64_t pickup_id, std::int64_t round_trip_us) {
  protocol::PickupStatus ps;
  ps.phase = to_wire(st.phase);
  ps.pickup_id = pickup_id;
  ps.retries = static_cast<std::uint8_t>(std::min(st.retries, 255));
  ps.tag_id = st.tag_id;
  ps.size_px = static_cast<float>(st.size_px);
  if (!std::isfinite(ps.size_px)) ps.size_px = 0;
  ps.target_size_px = static_cast<float>(st.target_size_px);
  ps.error_x_px = static_cast<float>(st.error_x_px);
  ps.error_y_px = static_cast<float>(st.error_y_px);
  ps.lambda_per_s = static_cast<float>(st.lambda_used);
  ps.elapsed_s = static_cast<float>(st.elapsed_s);
  ps.round_trip_ms = static_cast<float>(round_trip_us) / 1000.0F;
  ps.reason = reason_text(st.reason_code, st.elapsed_s);
  return ps;
}

bool running(ibvs::Phase phase) {
  return phase != ibvs::Phase::done && phase != ibvs::Phase::failed && phase != ibvs::Phase::idle;
}

}  // namespace

void PickupSessionConfig::validate() const {
  if (pickup_ttl_ms < 50) throw std::invalid_argument("pickup_ttl_ms must be >= 50 ms");
  if (stop_copies < 1 || stop_copies > 10) throw std::invalid_argument("stop_copies must be 1..10");
  if (final_status_repeat_us < 0) throw std::invalid_argument("final_status_repeat_us must be >= 0");
  // The paper's cloud loop runs at 3 to 5 Hz; beyond these bounds the loop is a configuration mistake.
  if (!(controller.rate_hz >= 0.5 && controller.rate_hz <= 50)) {
    throw std::invalid_argument("controller.rate_hz (the cloud loop's rate) must be 0.5..50 Hz");
  }
  ibvs::validate(controller, camera);
}

PickupSession::PickupSession(std::uint32_t robot_id, const PickupSessionConfig& config)
    : robot_id_(robot_id), config_((config.validate(), config)), controller_(config.controller, config.camera) {}

void PickupSession::reconfigure(const PickupSessionConfig& config) {
  config.validate();
  if (active_) {
    next_config_ = config;
    return;
  }
  config_ = config;
  controller_ = ibvs::PickupController(config_.controller, config_.camera);
  next_config_.reset();
}

bool PickupSession::restart_with(const PickupSessionConfig& config) {
  config.validate();
  if (!active_ || grasp_sent_) {
    reconfigure(config);
    return false;
  }
  config_ = config;
  next_config_.reset();
  controller_ = ibvs::PickupController(config_.controller, config_.camera);
  controller_.start(started_us_, requested_tag_id_);
  last_phase_ = ibvs::Phase::idle;
  return true;
}

void PickupSession::start(std::int64_t now_us, std::uint64_t pickup_id, int tag_id, PickupOutput& out) {
  if (next_config_) {
    config_ = *next_config_;
    controller_ = ibvs::PickupController(config_.controller, config_.camera);
    next_config_.reset();
  }
  final_status_.reset();  // an earlier run's outcome must not be repeated into this one
  controller_.start(now_us, tag_id);
  active_ = true;
  started_us_ = now_us;
  requested_tag_id_ = tag_id;
  pickup_id_ = pickup_id;
  grasp_sent_ = false;
  last_phase_ = ibvs::Phase::idle;
  const int target = controller_.status().tag_id;
  out.log.push_back("pickup started for robot " + std::to_string(robot_id_) +
                    (target >= 0 ? " (tag " + std::to_string(target) + ")" : " (the largest tag in view)"));
  out.to_operators.push_back(protocol::Event{EventCode::pickup_started, "automatic pickup started"});
}

bool PickupSession::end(std::int64_t now_us, const std::string& why, protocol::EventCode code, PickupOutput& out) {
  if (!active_) return false;
  controller_.cancel(now_us);
  active_ = false;
  out.log.push_back("pickup of robot " + std::to_string(robot_id_) + " ended: " + why);
  send_stops(now_us, out);
  out.to_robot.push_back(protocol::Mode{protocol::ModeKind::cancel_pickup, -1, pickup_seq_});
  if (!final_status_) {
    // Ended from outside (a cancel, an e-stop): the operators learn it from a status of this pickup
    // too, repeated as an outcome is, since the event alone names no pickup and may be lost. failed
    // for an ending the operators are told is a failure, else idle (ended without an outcome).
    protocol::PickupStatus status = to_wire(controller_.status(), pickup_id_, 0);
    status.phase = code == EventCode::pickup_failed ? protocol::PickupPhase::failed : protocol::PickupPhase::idle;
    status.reason = why.substr(0, protocol::kMaxTextBytes);
    final_status_ = status;
    final_reason_ = ibvs::Reason::cancelled;
    final_status_until_us_ = now_us + config_.final_status_repeat_us;
    out.to_operators.push_back(status);
  }
  out.to_operators.push_back(protocol::Event{code, "pickup ended: " + why});
  return true;
}

bool PickupSession::on_operator_drove(std::int64_t now_us, PickupOutput& out) {
  if (!active_) return false;
  controller_.cancel(now_us);
  active_ = false;
  out.log.push_back("pickup of robot " + std::to_string(robot_id_) + " cancelled: the operator drove");
  return true;
}

bool PickupSession::on_robot_gone(std::int64_t now_us) {
  if (!active_) return false;
  controller_.cancel(now_us);
  active_ = false;
  return true;
}

void PickupSession::on_telemetry(const protocol::Telemetry& tel, std::optional<std::int64_t> robot_time_on_server_us,
                                 std::int64_t now_us) {
  if (robot_time_on_server_us) {
    controller_.on_robot_motion(
        ibvs::RobotMotion{*robot_time_on_server_us, tel.odom_x_m, tel.odom_y_m, tel.odom_heading_rad, tel.height_m});
  }
  if (!active_ || !grasp_sent_) return;
  if (tel.arm_phase != protocol::ArmPhase::idle) grasp_acted_ = true;
  if (protocol::hands_on_box(tel.arm_phase)) controller_.on_hands_closed();
  if (tel.box_grasped && tel.arm_phase == protocol::ArmPhase::holding) {
    controller_.on_grasp_result(true, now_us);
    grasp_sent_ = false;
  } else if (tel.arm_phase == protocol::ArmPhase::failed) {
    controller_.on_grasp_result(false, now_us);
    grasp_sent_ = false;
  }
}

void PickupSession::on_features(const ibvs::Features& features) {
  if (active_) controller_.on_features(features);
}

void PickupSession::on_round_trip(std::int64_t rtt_us) { controller_.set_round_trip_us(rtt_us); }

PickupStep PickupSession::step(std::int64_t now_us, std::int64_t round_trip_us, PickupOutput& out) {
  PickupStep result;
  if (!active_) {
    if (final_status_ && now_us < final_status_until_us_) out.to_operators.push_back(*final_status_);
    return result;
  }
  result.stepped = true;
  result.command = controller_.step(now_us);
  result.status = controller_.status();
  const ibvs::PickupCommand& cmd = result.command;
  const ibvs::PickupStatus& st = result.status;
  if (running(st.phase)) {
    ++pickup_seq_;
    out.to_robot.push_back(protocol::Drive{CommandSource::pickup, true, config_.pickup_ttl_ms, cmd.linear_mps,
                                           cmd.yaw_rate_radps, cmd.height_rate_mps, pickup_seq_, now_us});
    if (cmd.grasp && !grasp_sent_) {
      grasp_sent_ = true;
      grasp_acted_ = false;
      ++arm_seq_;
      send_arm(protocol::ArmActionKind::grasp, config_.stop_copies, out);
      out.log.push_back("robot " + std::to_string(robot_id_) + ": grasp");
    } else if (cmd.grasp && !grasp_acted_) {
      // Until telemetry shows the arms moving, the request is repeated every step (same id: the
      // edge acts once), so a burst that took every copy does not stall the grasp until its time-out.
      send_arm(protocol::ArmActionKind::grasp, 1, out);
    }
    if (cmd.abort_grasp && grasp_sent_) {
      grasp_sent_ = false;
      ++arm_seq_;
      send_arm(protocol::ArmActionKind::release, config_.stop_copies, out);
    }
  }
  const protocol::PickupStatus status = to_wire(st, pickup_id_, round_trip_us);
  out.to_operators.push_back(status);
  if (st.phase == ibvs::Phase::done || st.phase == ibvs::Phase::failed) {
    final_status_ = status;
    final_reason_ = st.reason_code;
    final_status_until_us_ = now_us + config_.final_status_repeat_us;
  }
  if (st.phase != last_phase_) {
    out.log.push_back("robot " + std::to_string(robot_id_) + ": pickup phase " + ibvs::to_string(st.phase) + " (" +
                      status.reason + ")");
    last_phase_ = st.phase;
  }
  if (st.phase == ibvs::Phase::done) {
    result.ended = PickupEnd::done;
    result.duration_s = static_cast<double>(now_us - started_us_) * 1e-6;
    active_ = false;
    send_stops(now_us, out);
    out.to_operators.push_back(protocol::Event{EventCode::pickup_succeeded, "box grasped"});
  } else if (st.phase == ibvs::Phase::failed) {
    result.ended = PickupEnd::failed;
    end(now_us, status.reason, EventCode::pickup_failed, out);
  }
  return result;
}

PickupCheckpoint PickupSession::checkpoint() const {
  PickupCheckpoint c;
  c.controller = controller_.state();
  c.active = active_;
  c.started_us = started_us_;
  c.last_phase = last_phase_;
  c.pickup_id = pickup_id_;
  c.pickup_seq = pickup_seq_;
  c.arm_seq = arm_seq_;
  c.grasp_sent = grasp_sent_;
  c.grasp_acted = grasp_acted_;
  if (final_status_) c.final_status = PickupFinalStatus{*final_status_, final_reason_, final_status_until_us_};
  return c;
}

void PickupSession::restore(const PickupCheckpoint& c) {
  controller_.restore(c.controller);
  active_ = c.active;
  started_us_ = c.started_us;
  last_phase_ = c.last_phase;
  pickup_id_ = c.pickup_id;
  pickup_seq_ = c.pickup_seq;
  arm_seq_ = c.arm_seq;
  grasp_sent_ = c.grasp_sent;
  grasp_acted_ = c.grasp_acted;
  final_status_.reset();
  final_reason_ = ibvs::Reason::not_started;
  final_status_until_us_ = 0;
  if (c.final_status) {
    final_status_ = c.final_status->status;
    final_status_->reason = reason_text(c.final_status->reason, final_status_->elapsed_s);
    final_reason_ = c.final_status->reason;
    final_status_until_us_ = c.final_status->until_us;
  }
}

void shift_times(PickupCheckpoint& c, std::int64_t delta_us) {
  c.started_us += delta_us;
  if (c.final_status) c.final_status->until_us += delta_us;
  ibvs::shift_times(c.controller, delta_us);
}

void PickupSession::send_arm(protocol::ArmActionKind action, int copies, PickupOutput& out) const {
  // The robot's id in the high half, the request's number in the low half.
  const std::uint64_t id = (std::uint64_t{robot_id_} << 32) | arm_seq_;
  for (int i = 0; i < copies; ++i) out.to_robot.push_back(protocol::Arm{action, id});
}

void PickupSession::send_stops(std::int64_t now_us, PickupOutput& out) {
  // Stop the pickup source explicitly (several copies), instead of waiting for its window to expire.
  ++pickup_seq_;
  for (int i = 0; i < config_.stop_copies; ++i) {
    out.to_robot.push_back(protocol::Stop{CommandSource::pickup, static_cast<std::uint8_t>(i), pickup_seq_, now_us});
  }
}

}  // namespace fogbot::server
