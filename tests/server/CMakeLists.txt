# Tests of the server's pure parts (fogbot::server_core); server/vision and server/ibvs have their own
# folders.
fogbot_add_test(fogbot_server_unit_tests
  SOURCES sessions_test.cpp ping_schedule_test.cpp detection_mapping_test.cpp pickup_session_test.cpp
          relay_test.cpp relay_cluster_test.cpp robot_state_test.cpp server_report_test.cpp
  LIBS fogbot::server_core)

# The configuration and the adapter (ServerNode on loopback sockets).
fogbot_add_test(fogbot_server_node_tests SOURCES server_config_test.cpp server_node_test.cpp LIBS fogbot::server_node)

# Counts every global operator new, so it is a binary of its own.
fogbot_add_test(fogbot_server_alloc_tests SOURCES relay_alloc_test.cpp LIBS fogbot::server_core)

# The fleet: its pure parts, and the relay nodes on a real NATS cluster.
add_subdirectory(cluster)
