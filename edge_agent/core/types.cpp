#include "edge_agent/core/types.hpp"

namespace fogbot::edge {

const char* to_string(Source source) {
  switch (source) {
    case Source::teleop: return "teleop";
    case Source::pickup: return "pickup";
  }
  return "unknown";
}

const char* to_string(LivenessMode mode) {
  switch (mode) {
    case LivenessMode::fixed: return "fixed";
    case LivenessMode::adaptive: return "adaptive";
  }
  return "unknown";
}

const char* to_string(LivenessState state) {
  switch (state) {
    case LivenessState::stopped: return "stopped";
    case LivenessState::active: return "active";
    case LivenessState::holding: return "holding";
    case LivenessState::ramping_down: return "ramping_down";
    case LivenessState::estopped: return "estopped";
    case LivenessState::link_lost: return "link_lost";
  }
  return "unknown";
}

const char* to_string(ArmRequest request) {
  switch (request) {
    case ArmRequest::none: return "none";
    case ArmRequest::grasp: return "grasp";
    case ArmRequest::release: return "release";
    case ArmRequest::clap: return "clap";
    case ArmRequest::disco: return "disco";
  }
  return "unknown";
}

const char* to_string(EdgeEvent event) {
  switch (event) {
    case EdgeEvent::none: return "none";
    case EdgeEvent::source_on: return "source_on";
    case EdgeEvent::window_expired: return "window_expired";
    case EdgeEvent::deadman_released: return "deadman_released";
    case EdgeEvent::stop_received: return "stop_received";
    case EdgeEvent::estop_latched: return "estop_latched";
    case EdgeEvent::estop_released: return "estop_released";
    case EdgeEvent::link_lost: return "link_lost";
    case EdgeEvent::link_restored: return "link_restored";
    case EdgeEvent::stale_dropped: return "stale_dropped";
    case EdgeEvent::pickup_cancelled_by_operator: return "pickup_cancelled_by_operator";
    case EdgeEvent::pickup_cancelled: return "pickup_cancelled";
    case EdgeEvent::pickup_started: return "pickup_started";
  }
  return "unknown";
}

}  // namespace fogbot::edge
