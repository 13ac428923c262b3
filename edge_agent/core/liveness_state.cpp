#include "edge_agent/core/liveness_state.hpp"

namespace fogbot::edge {

LivenessState classify_state(const StateInput& input) {
  if (input.estop) return LivenessState::estopped;
  if (!input.link_up) return LivenessState::link_lost;
  if (input.selected.has_value()) return input.fresh ? LivenessState::active : LivenessState::holding;
  return input.at_rest ? LivenessState::stopped : LivenessState::ramping_down;
}

}  // namespace fogbot::edge
