# System tests: the real programs on 127.0.0.1. They run one at a time (RUN_SERIAL): timing matters.
add_executable(system_test edge_system_test.cpp pickup_system_test.cpp balancer_link_system_test.cpp
                           serial_link_system_test.cpp edge_camera_system_test.cpp failover_system_test.cpp
                           fleet_system_test.cpp camera_fec_system_test.cpp session_limit_system_test.cpp
                           policer_system_test.cpp)
target_link_libraries(system_test PRIVATE fogbot::transport fogbot::scenario_report fogbot::nats_cluster fogbot::json
                      fogbot::sim_camera fogbot::vision fogbot::camera_model_file fogbot::opencv fogbot::robot_emulator
                      GTest::gtest GTest::gtest_main fogbot::warnings fogbot::root_include)
target_compile_definitions(system_test PRIVATE FOGBOT_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
set_target_properties(system_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_dependencies(system_test fogbot-server fogbot-edge fogbot-sim fogbot-serial-emulator)
gtest_discover_tests(system_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS system RUN_SERIAL TRUE TIMEOUT 120)

add_test(NAME programs_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(programs_cli PROPERTIES LABELS system TIMEOUT 60)
