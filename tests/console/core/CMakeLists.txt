fogbot_add_test(fogbot_console_core_tests
  SOURCES
    action_feedback_test.cpp
    command_log_test.cpp
    commands_test.cpp
    half_block_test.cpp
    input_arbiter_test.cpp
    joystick_test.cpp
    keyboard_test.cpp
    link_stats_test.cpp
    mcap_writer_test.cpp
    pickup_tracking_test.cpp
    remote_teleop_test.cpp
    robot_listing_test.cpp
    script_parser_test.cpp
    script_player_test.cpp
    script_run_test.cpp
    session_channels_test.cpp
    session_records_test.cpp
    view_test.cpp
    view_quality_test.cpp
  LIBS fogbot::console_core)

# The independent reader: Foxglove's @mcap/core, installed into the build directory (never globally)
# by a CTest fixture, reads a sample recording written by our writer.
find_program(FOGBOT_NODE node)
find_program(FOGBOT_NPM npm)
add_executable(fogbot_console_mcap_sample mcap_sample.cpp)
target_link_libraries(fogbot_console_mcap_sample PRIVATE fogbot::console_core fogbot::opencv
                      fogbot::warnings fogbot::root_include)
set_target_properties(fogbot_console_mcap_sample PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${PROJECT_BINARY_DIR}/tests)
if(FOGBOT_NODE AND FOGBOT_NPM)
  set(FOGBOT_MCAP_READER_DIR ${PROJECT_BINARY_DIR}/mcap-reader)
  add_test(NAME console.mcap_reader_install
           COMMAND ${FOGBOT_NPM} install --prefix ${FOGBOT_MCAP_READER_DIR} --no-audit --no-fund
                   --loglevel=error @mcap/core)
  set_tests_properties(console.mcap_reader_install PROPERTIES FIXTURES_SETUP console_mcap_reader
                       TIMEOUT 300 LABELS unit)
  add_test(NAME console.mcap_sample_write
           COMMAND fogbot_console_mcap_sample ${CMAKE_CURRENT_BINARY_DIR}/sample.mcap)
  set_tests_properties(console.mcap_sample_write PROPERTIES FIXTURES_SETUP console_mcap_sample
                       LABELS unit)
  add_test(NAME console.mcap_reader_validates
           COMMAND ${FOGBOT_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/mcap_check.cjs
                   ${CMAKE_CURRENT_BINARY_DIR}/sample.mcap --min-messages 25
                   --require-topic /robot/camera --require-topic /console/command
                   --require-topic /robot/telemetry --require-topic /server/detections
                   --require-topic /server/pickup --require-topic /robot/log
                   --require-topic /robot/camera/annotations --require-topic /robot/pose
                   --require-topic /console/link)
  set_tests_properties(console.mcap_reader_validates PROPERTIES
                       FIXTURES_REQUIRED "console_mcap_reader;console_mcap_sample"
                       ENVIRONMENT "NODE_PATH=${FOGBOT_MCAP_READER_DIR}/node_modules"
                       PASS_REGULAR_EXPRESSION "\"ok\":true" LABELS unit)
endif()
