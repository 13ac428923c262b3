#pragma once
// Which source shapes the set-point, highest priority first: e-stop, explicit stop, operator teleop,
// automatic pickup (the server's IBVS commands). Explicit stops act when they arrive (they switch
// their source off in SourceChannel), so here they appear as a source that is not on. A pure
// function, like twist_mux's priority selection, but evaluated every tick so silence means a stop.

#include <optional>

#include "edge_agent/core/types.hpp"

namespace fogbot::edge {

struct MuxInput {
  bool estop = false;
  bool teleop_on = false;     ///< teleop switch on (live, deadman)
  bool teleop_input = false;  ///< teleop's latest command asks for motion (nonzero)
  bool pickup_on = false;     ///< pickup switch on (live, deadman)
  bool pickup_cancelled = false;
};

struct MuxDecision {
  std::optional<Source> selected;
  bool cancel_pickup = false;  ///< operator drive input during a pickup: the human takes over
};

/// Selects the source. Teleop with motion input wins over a pickup and cancels it; a live teleop with
/// zero input yields to a running pickup (an idle operator does not block the automation).
MuxDecision select_source(const MuxInput& input);

}  // namespace fogbot::edge
