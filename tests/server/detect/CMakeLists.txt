# Tests of the detection workers (docs/fleet.md, "Detection workers"): the signed jobs and replies and
# the offload policy (pure), and a job through the vision pipeline against local detection on the
# same rendered frames (test-only dependency on fogbot::sim_camera, as the vision tests).
fogbot_add_test(fogbot_detect_unit_tests
  SOURCES detect_job_test.cpp offload_policy_test.cpp settings_cache_test.cpp
  LIBS fogbot::detect_core fogbot::sodium)

if(TARGET fogbot::sim_camera)
  fogbot_add_test(fogbot_detect_service_tests
    SOURCES ../vision/vision_scene.cpp detect_service_test.cpp
    LIBS fogbot::detect_service fogbot::detector_node fogbot::sim_camera fogbot::opencv)
endif()

# System tests: nats-server, fogbot-server with --detect-offload always and two fogbot-detector
# processes; and fogbot-server with --detect-offload auto, one worker and a robot streaming faster
# than the node's detection (about 15 s); on 127.0.0.1 (RUN_SERIAL: timing matters).
if(TARGET fogbot::sim_camera)
  add_executable(fogbot_detect_system_tests detect_system_test.cpp ../vision/vision_scene.cpp)
  target_link_libraries(fogbot_detect_system_tests PRIVATE fogbot::server_node fogbot::nats_cluster fogbot::sim_camera
                        fogbot::opencv GTest::gtest GTest::gtest_main fogbot::warnings fogbot::root_include)
  target_compile_definitions(fogbot_detect_system_tests PRIVATE FOGBOT_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
  set_target_properties(fogbot_detect_system_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  add_dependencies(fogbot_detect_system_tests fogbot-server fogbot-detector)
  gtest_discover_tests(fogbot_detect_system_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS system RUN_SERIAL TRUE TIMEOUT 90)
endif()
