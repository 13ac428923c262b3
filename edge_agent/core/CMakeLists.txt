# The edge agent's pure command core: liveness, estimator, ramps, mux, states, request gate, the relay
# node it obeys (no sockets, no clock).
add_library(fogbot_edge_core
  arrival_estimator.cpp
  attach_policy.cpp
  command_mux.cpp
  command_unit.cpp
  config.cpp
  event_buffer.cpp
  false_stop_model.cpp
  height_control.cpp
  jerk_limited_ramp.cpp
  liveness_state.cpp
  request_gate.cpp
  sequence_tracker.cpp
  source_channel.cpp
  types.cpp)
add_library(fogbot::edge_core ALIAS fogbot_edge_core)
target_link_libraries(fogbot_edge_core PUBLIC fogbot::root_include fogbot::relay_rotation PRIVATE fogbot::warnings)
