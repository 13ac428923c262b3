#pragma once
// The liveness state reported in telemetry, derived each tick from the unit's facts (a pure
// function, so the precedence is written down once): estopped > link_lost > active/holding >
// ramping_down > stopped.

#include <optional>

#include "edge_agent/core/types.hpp"

namespace fogbot::edge {

struct StateInput {
  bool estop = false;
  bool link_up = true;
  std::optional<Source> selected;
  bool fresh = false;    ///< the selected source delivered an accepted packet since the previous tick
  bool at_rest = true;   ///< every ramp is settled at zero velocity
};

LivenessState classify_state(const StateInput& input);

}  // namespace fogbot::edge
