fogbot_add_test(fogbot_edge_core_tests
  SOURCES
    arrival_estimator_test.cpp
    attach_policy_test.cpp
    command_mux_test.cpp
    command_unit_relay_move_test.cpp
    command_unit_requests_test.cpp
    command_unit_test.cpp
    config_test.cpp
    false_stop_model_test.cpp
    height_control_test.cpp
    jerk_limited_ramp_test.cpp
    no_allocation_test.cpp
    request_gate_test.cpp
    scenario_test.cpp
    sequence_tracker_test.cpp
    source_channel_test.cpp
  LIBS fogbot::edge_core)
