# Tests of the fleet (docs/fleet.md). The pure parts (fogbot::cluster_core) are unit tests; the NATS
# link and the relay nodes run against a real three-server NATS cluster with JetStream on loopback
# (scenario/nats_cluster.hpp) and are system tests, one at a time.
fogbot_add_test(fogbot_cluster_unit_tests
  SOURCES cluster_config_test.cpp signed_record_test.cpp attach_registry_test.cpp node_clocks_test.cpp
          remote_routes_test.cpp fleet_list_test.cpp checkpoint_policy_test.cpp kv_queue_test.cpp
  LIBS fogbot::cluster_core)

# System tests: real nats-server processes (and fogbot-server for the fleet's failure cases) on
# 127.0.0.1, one at a time (RUN_SERIAL): timing matters.
add_executable(fogbot_cluster_system_tests nats_cluster_test.cpp nats_link_system_test.cpp fleet_system_test.cpp
               fleet_node_test.cpp)
target_link_libraries(fogbot_cluster_system_tests PRIVATE fogbot::server_node fogbot::nats_cluster fogbot::stats_json
                      GTest::gtest GTest::gtest_main fogbot::warnings fogbot::root_include)
target_compile_definitions(fogbot_cluster_system_tests PRIVATE FOGBOT_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
set_target_properties(fogbot_cluster_system_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_dependencies(fogbot_cluster_system_tests fogbot-server)
gtest_discover_tests(fogbot_cluster_system_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS system RUN_SERIAL TRUE TIMEOUT 60)
