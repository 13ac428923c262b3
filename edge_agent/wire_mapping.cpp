#include "edge_agent/wire_mapping.hpp"

namespace fogbot::edge {

Source source_of(protocol::CommandSource source) {
  switch (source) {
    case protocol::CommandSource::teleop: return Source::teleop;
    case protocol::CommandSource::pickup: return Source::pickup;
  }
  return Source::teleop;  // unreachable: the decoder rejects other values as bad_value
}

protocol::CommandSource to_wire(Source source) {
  switch (source) {
    case Source::teleop: return protocol::CommandSource::teleop;
    case Source::pickup: return protocol::CommandSource::pickup;
  }
  return protocol::CommandSource::teleop;
}

protocol::LivenessState to_wire(LivenessState state) {
  switch (state) {
    case LivenessState::stopped: return protocol::LivenessState::stopped;
    case LivenessState::active: return protocol::LivenessState::active;
    case LivenessState::holding: return protocol::LivenessState::holding;
    case LivenessState::ramping_down: return protocol::LivenessState::ramping_down;
    case LivenessState::estopped: return protocol::LivenessState::estopped;
    case LivenessState::link_lost: return protocol::LivenessState::link_lost;
  }
  return protocol::LivenessState::stopped;
}

ArmRequest arm_request_of(protocol::ArmActionKind action) {
  switch (action) {
    case protocol::ArmActionKind::grasp: return ArmRequest::grasp;
    case protocol::ArmActionKind::release: return ArmRequest::release;
    case protocol::ArmActionKind::clap: return ArmRequest::clap;
    case protocol::ArmActionKind::disco: return ArmRequest::disco;
  }
  return ArmRequest::none;
}

std::optional<protocol::ArmActionKind> to_wire(ArmRequest request) {
  switch (request) {
    case ArmRequest::none: return std::nullopt;
    case ArmRequest::grasp: return protocol::ArmActionKind::grasp;
    case ArmRequest::release: return protocol::ArmActionKind::release;
    case ArmRequest::clap: return protocol::ArmActionKind::clap;
    case ArmRequest::disco: return protocol::ArmActionKind::disco;
  }
  return std::nullopt;
}

ModeRequest mode_request_of(protocol::ModeKind mode) {
  switch (mode) {
    case protocol::ModeKind::teleop: return ModeRequest::teleop;
    case protocol::ModeKind::start_pickup: return ModeRequest::start_pickup;
    case protocol::ModeKind::cancel_pickup: return ModeRequest::cancel_pickup;
  }
  return ModeRequest::teleop;  // unreachable: the decoder rejects other values as bad_value
}

std::optional<protocol::EventCode> event_code_of(EdgeEvent event) {
  switch (event) {
    case EdgeEvent::window_expired: return protocol::EventCode::window_expired;
    case EdgeEvent::stop_received: return protocol::EventCode::stop_received;
    case EdgeEvent::estop_latched: return protocol::EventCode::estop_latched;
    case EdgeEvent::estop_released: return protocol::EventCode::estop_released;
    case EdgeEvent::link_lost: return protocol::EventCode::link_lost;
    case EdgeEvent::link_restored: return protocol::EventCode::link_restored;
    case EdgeEvent::pickup_cancelled_by_operator: return protocol::EventCode::pickup_cancelled_by_operator;
    // The server announces pickups itself (it runs them); the rest is the edge's own business.
    case EdgeEvent::none:
    case EdgeEvent::source_on:
    case EdgeEvent::deadman_released:
    case EdgeEvent::stale_dropped:
    case EdgeEvent::pickup_cancelled:
    case EdgeEvent::pickup_started: return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace fogbot::edge
