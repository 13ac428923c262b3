# The edge agent's adapter-side pure parts: the wire mapping, the telemetry message, the box-clear
# record, and fogbot-edge's command line (tests/edge_agent/core/ is the command core's).
fogbot_add_test(fogbot_edge_wire_tests
  SOURCES wire_mapping_test.cpp telemetry_test.cpp
  LIBS fogbot::edge_wire)
fogbot_add_test(fogbot_edge_node_tests
  SOURCES box_clear_record_test.cpp path_at_limit_test.cpp edge_program_test.cpp camera_info_sender_test.cpp camera_capture_test.cpp
  LIBS fogbot::edge_node fogbot::opencv)

# The serial balancer link: its pure parts, and the device and backend over pseudo-terminal pairs.
fogbot_add_test(fogbot_edge_serial_tests
  SOURCES serial_link_health_test.cpp serial_wire_test.cpp
  LIBS fogbot::edge_node)
if(TARGET fogbot::serial_host)
  target_sources(fogbot_edge_serial_tests PRIVATE serial_balancer_test.cpp)
  target_link_libraries(fogbot_edge_serial_tests PRIVATE fogbot::serial_host)
endif()
