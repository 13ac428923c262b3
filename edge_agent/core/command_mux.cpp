#include "edge_agent/core/command_mux.hpp"

namespace fogbot::edge {

MuxDecision select_source(const MuxInput& input) {
  MuxDecision decision;
  if (input.estop) return decision;
  const bool operator_drives = input.teleop_on && input.teleop_input;
  decision.cancel_pickup = operator_drives && input.pickup_on && !input.pickup_cancelled;
  const bool pickup_allowed = input.pickup_on && !input.pickup_cancelled && !decision.cancel_pickup;
  if (operator_drives) {
    decision.selected = Source::teleop;
  } else if (pickup_allowed) {
    decision.selected = Source::pickup;
  } else if (input.teleop_on) {
    decision.selected = Source::teleop;
  }
  return decision;
}

}  // namespace fogbot::edge
