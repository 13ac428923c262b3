#include "console/protocol_mapping.hpp"

#include "console/core/pickup_tracking.hpp"

namespace fogbot::console {
namespace {

protocol::ArmActionKind arm_kind(ArmAction action) {
  switch (action) {
    case ArmAction::grasp: return protocol::ArmActionKind::grasp;
    case ArmAction::release: return protocol::ArmActionKind::release;
    case ArmAction::clap: return protocol::ArmActionKind::clap;
    case ArmAction::disco: return protocol::ArmActionKind::disco;
  }
  return protocol::ArmActionKind::grasp;
}

}  // namespace

CommandEncoder::CommandEncoder(std::uint64_t first_seq, std::uint16_t ttl_ms)
    : base_(first_seq), next_seq_(first_seq), ttl_ms_(ttl_ms) {}

protocol::Message CommandEncoder::encode(const Command& command, std::int64_t now_us) {
  switch (command.kind) {
    case CommandKind::drive: {
      protocol::Drive drive;
      drive.source = protocol::CommandSource::teleop;
      drive.deadman = true;  // an input holds it; release is an explicit stop
      drive.ttl_ms = ttl_ms_;
      drive.linear_mps = static_cast<float>(command.drive.linear_mps);
      drive.yaw_rate_radps = static_cast<float>(command.drive.yaw_rate_radps);
      drive.height_rate_mps = static_cast<float>(command.drive.height_rate_mps);
      drive.origin_seq = next_seq_++;
      drive.origin_time_us = now_us;
      return drive;
    }
    case CommandKind::stop: {
      if (command.command_id != stop_command_id_ || stop_seq_ == 0) {
        stop_command_id_ = command.command_id;
        stop_seq_ = next_seq_++;
      }
      protocol::Stop stop;
      stop.source = protocol::CommandSource::teleop;
      stop.copy = command.copy;
      stop.origin_seq = stop_seq_;
      stop.origin_time_us = now_us;
      return stop;
    }
    case CommandKind::estop: return protocol::EStop{command.copy, now_us};
    case CommandKind::estop_release: return protocol::EStopRelease{command.copy, now_us};
    case CommandKind::arm: return protocol::Arm{arm_kind(command.arm), action_seq(command.command_id)};
    case CommandKind::pickup_start:
      return protocol::Mode{protocol::ModeKind::start_pickup, command.tag_id,
                            action_seq(command.command_id)};
    case CommandKind::pickup_cancel:
      return protocol::Mode{protocol::ModeKind::cancel_pickup, -1, action_seq(command.command_id)};
  }
  return protocol::Stop{};
}

const char* event_name(protocol::EventCode code) {
  switch (code) {
    case protocol::EventCode::info: return "info";
    case protocol::EventCode::pickup_cancelled_by_operator: return "pickup cancelled by operator";
    case protocol::EventCode::estop_latched: return "e-stop latched";
    case protocol::EventCode::estop_released: return "e-stop released";
    case protocol::EventCode::link_lost: return "link lost";
    case protocol::EventCode::link_restored: return "link restored";
    case protocol::EventCode::window_expired: return "window expired";
    case protocol::EventCode::stop_received: return "stop received";
    case protocol::EventCode::pickup_started: return "pickup started";
    case protocol::EventCode::pickup_succeeded: return "pickup succeeded";
    case protocol::EventCode::pickup_failed: return "pickup failed";
    case protocol::EventCode::robot_fell: return "robot fell";
    case protocol::EventCode::session_expired: return "session expired";
    case protocol::EventCode::relay_moved: return "relay moved";
  }
  return "event";
}

void apply_telemetry(const protocol::Telemetry& t, RobotStatus& status, LinkView& link) {
  status.telemetry_seen = true;
  status.liveness = protocol::to_string(t.liveness_state);
  status.estopped = t.estopped;
  status.fell = t.fell;
  status.box_grasped = t.box_grasped;
  status.linear_mps = t.linear_mps;
  status.yaw_rate_radps = t.yaw_rate_radps;
  status.height_m = t.height_m;
  status.lean_rad = t.lean_rad;
  status.mode = t.fell ? "fallen" : t.estopped ? "estop" : t.pickup_active ? "pickup" : "teleop";
  on_pickup_active(t.pickup_active, status);
  link.window_ms = t.teleop.window_ms;
  link.auth_rejects = t.rejected;
}

bool apply_pickup_status(const protocol::PickupStatus& p, RobotStatus& status, PickupView& view) {
  PickupReport report = PickupReport::running;
  switch (p.phase) {
    case protocol::PickupPhase::idle: report = PickupReport::idle; break;
    case protocol::PickupPhase::done: report = PickupReport::succeeded; break;
    case protocol::PickupPhase::failed: report = PickupReport::failed; break;
    case protocol::PickupPhase::approach:
    case protocol::PickupPhase::align_height:
    case protocol::PickupPhase::grasp:
    case protocol::PickupPhase::lost:
    case protocol::PickupPhase::back_off: report = PickupReport::running; break;
  }
  // A status of the pickup before the one the console follows shows nothing: that pickup is over.
  if (!on_pickup_status(p.pickup_id, report, status)) return false;
  view.phase = protocol::to_string(p.phase);
  view.tag_id = p.tag_id;
  view.size_px = p.size_px;
  view.target_size_px = p.target_size_px;
  view.error_x_px = p.error_x_px;
  view.error_y_px = p.error_y_px;
  view.elapsed_s = p.elapsed_s;
  view.reason = p.reason;
  status.pickup_phase = view.phase;
  view.active = report == PickupReport::running;
  return true;
}

std::string apply_event(const protocol::Event& event, RobotStatus& status) {
  switch (event.code) {
    case protocol::EventCode::pickup_succeeded: on_pickup_event(PickupOutcome::succeeded, status); break;
    case protocol::EventCode::pickup_failed: on_pickup_event(PickupOutcome::failed, status); break;
    case protocol::EventCode::pickup_cancelled_by_operator: on_pickup_event(PickupOutcome::cancelled, status); break;
    case protocol::EventCode::pickup_started: on_pickup_event(PickupOutcome::running, status); break;
    case protocol::EventCode::robot_fell: status.fell = true; break;
    default: break;
  }
  std::string line = event_name(event.code);
  if (!event.text.empty()) line += ": " + event.text;
  return line;
}

}  // namespace fogbot::console
