// The message set's names (for logs, reports and the console) and its small helpers.
#include <cstring>

#include "protocol/codec.hpp"

namespace fogbot::protocol {

const char* to_string(Reject reason) {
  switch (reason) {
    case Reject::none: return "none";
    case Reject::truncated: return "truncated";
    case Reject::too_large: return "too_large";
    case Reject::bad_magic: return "bad_magic";
    case Reject::bad_version: return "bad_version";
    case Reject::unknown_type: return "unknown_type";
    case Reject::bad_length: return "bad_length";
    case Reject::unknown_sender: return "unknown_sender";
    case Reject::bad_tag: return "bad_tag";
    case Reject::bad_value: return "bad_value";
    case Reject::replay: return "replay";
    case Reject::too_old: return "too_old";
    case Reject::count_: break;
  }
  return "unknown";
}

const char* to_string(MessageType type) {
  static constexpr const char* names[] = {"?",         "hello",      "hello_ack",      "drive",
                                          "stop",      "estop",      "estop_release",  "arm",
                                          "mode",      "telemetry",  "detections",     "frame_fragment",
                                          "ping",      "pong",       "pickup_status",  "event",
                                          "balancer_command", "balancer_state", "list_request",
                                          "robot_list", "camera_info", "camera_info_ack", "camera_feedback"};
  auto i = static_cast<std::size_t>(type);
  return i < std::size(names) ? names[i] : "?";
}

const char* to_string(HelloResult result) {
  switch (result) {
    case HelloResult::accepted: return "accepted";
    case HelloResult::not_allowed: return "not_allowed";
    case HelloResult::robot_unknown: return "robot_unknown";
    case HelloResult::full: return "full";
  }
  return "unknown";
}

const char* explain(HelloResult result) {
  switch (result) {
    case HelloResult::accepted: return "";
    case HelloResult::not_allowed: return "the node's key directory or access list does not admit this key in this role";
    case HelloResult::robot_unknown: return "the node holds no robot key of the id asked for";
    case HelloResult::full:
      return "the node is at its session limit (fogbot-server --max-sessions); the sessions it has are kept";
  }
  return "an unknown reason";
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

const char* to_string(ArmPhase phase) {
  switch (phase) {
    case ArmPhase::idle: return "idle";
    case ArmPhase::moving: return "moving";
    case ArmPhase::closing: return "closing";
    case ArmPhase::lifting: return "lifting";
    case ArmPhase::holding: return "holding";
    case ArmPhase::releasing: return "releasing";
    case ArmPhase::failed: return "failed";
    case ArmPhase::preset: return "preset";
  }
  return "unknown";
}

const char* to_string(PickupPhase phase) {
  switch (phase) {
    case PickupPhase::idle: return "idle";
    case PickupPhase::approach: return "approach";
    case PickupPhase::align_height: return "align_height";
    case PickupPhase::grasp: return "grasp";
    case PickupPhase::done: return "done";
    case PickupPhase::failed: return "failed";
    case PickupPhase::lost: return "lost";
    case PickupPhase::back_off: return "back_off";
  }
  return "unknown";
}

const char* to_string(RobotLinkState state) {
  switch (state) {
    case RobotLinkState::online: return "online";
    case RobotLinkState::silent: return "silent";
    case RobotLinkState::offline: return "offline";
  }
  return "unknown";
}

const char* to_string(ArmActionKind action) {
  switch (action) {
    case ArmActionKind::grasp: return "grasp";
    case ArmActionKind::release: return "release";
    case ArmActionKind::clap: return "clap";
    case ArmActionKind::disco: return "disco";
  }
  return "unknown";
}

MessageType type_of(const Message& message) {
  return static_cast<MessageType>(message.index() + 1);
}

bool FrameFragment::operator==(const FrameFragment& o) const {
  return frame_id == o.frame_id && capture_time_us == o.capture_time_us && width_px == o.width_px &&
         height_px == o.height_px && encoding == o.encoding && index == o.index && count == o.count && parity == o.parity &&
         offset == o.offset && total_bytes == o.total_bytes && data.size() == o.data.size() &&
         (data.empty() || std::memcmp(data.data(), o.data.data(), data.size()) == 0);
}

}  // namespace fogbot::protocol
