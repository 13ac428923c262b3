#pragma once
// The simulated arms' phases and actions as the protocol names them. Both enumerations are written
// out case by case, so that a phase added to one side fails to compile here instead of being
// misread on the other.
#include "protocol/messages.hpp"
#include "sim/balancer_types.hpp"

namespace fogbot::sim {

constexpr protocol::ArmPhase to_wire(ArmPhase phase) {
  switch (phase) {
    case ArmPhase::idle: return protocol::ArmPhase::idle;
    case ArmPhase::moving: return protocol::ArmPhase::moving;
    case ArmPhase::closing: return protocol::ArmPhase::closing;
    case ArmPhase::lifting: return protocol::ArmPhase::lifting;
    case ArmPhase::holding: return protocol::ArmPhase::holding;
    case ArmPhase::releasing: return protocol::ArmPhase::releasing;
    case ArmPhase::failed: return protocol::ArmPhase::failed;
    case ArmPhase::preset: return protocol::ArmPhase::preset;
  }
  return protocol::ArmPhase::idle;
}

constexpr ArmAction from_wire(protocol::ArmActionKind action) {
  switch (action) {
    case protocol::ArmActionKind::grasp: return ArmAction::grasp;
    case protocol::ArmActionKind::release: return ArmAction::release;
    case protocol::ArmActionKind::clap: return ArmAction::clap;
    case protocol::ArmActionKind::disco: return ArmAction::disco;
  }
  return ArmAction::none;
}

}  // namespace fogbot::sim
