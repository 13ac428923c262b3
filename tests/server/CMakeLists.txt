# Tests of the server's pure parts (fogbot::server_core); server/vision and server/ibvs have their own
# folders.
fogbot_add_test(fogbot_server_unit_tests
  SOURCES sessions_test.cpp ping_schedule_test.cpp detection_mapping_test.cpp pickup_session_test.cpp
          relay_test.cpp relay_cluster_test.cpp robot_state_test.cpp server_report_test.cpp robot_camera_test.cpp
          robot_checkpoint_test.cpp robot_checkpoint_shift_test.cpp robot_checkpoint_bad_input_test.cpp
          ingress_policer_test.cpp
  LIBS fogbot::server_core)
target_compile_definitions(fogbot_server_unit_tests PRIVATE FOGBOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The checkpoint decoder's bounded libFuzzer run (clang is on the machine; skipped without it), with the
# protocol's script.
find_program(FOGBOT_CLANGXX clang++)
if(FOGBOT_CLANGXX)
  add_test(NAME server_checkpoint_fuzz
           COMMAND ${PROJECT_SOURCE_DIR}/tests/protocol/fuzz_run.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR} 30
                   fogbot-fuzz-checkpoint protocol,protocol/transport,server/vision,server/ibvs,server
                   server/fuzz/corpus)
  set_tests_properties(server_checkpoint_fuzz PROPERTIES LABELS fuzz TIMEOUT 600)
endif()

# The configuration and the adapter (ServerNode on loopback sockets).
fogbot_add_test(fogbot_server_node_tests SOURCES server_config_test.cpp server_node_test.cpp camera_ingest_test.cpp
                server_node_policer_test.cpp
                LIBS fogbot::server_node fogbot::opencv)

# Counts every global operator new, so it is a binary of its own.
fogbot_add_test(fogbot_server_alloc_tests SOURCES relay_alloc_test.cpp LIBS fogbot::server_core)

# The fleet: its pure parts, and the relay nodes on a real NATS cluster.
add_subdirectory(cluster)

# Detection workers: the jobs' codec, the offload policy, a job through the pipeline.
add_subdirectory(detect)
