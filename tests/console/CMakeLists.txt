add_subdirectory(foxglove)

# Program tests of fogbot-console against a fake server + robot (fake_server.cpp): headless script
# runs, a bad script, the MCAP recording read by @mcap/core, and the ncurses interface through tmux.
add_executable(fogbot_console_fake_server fake_server.cpp)
target_link_libraries(fogbot_console_fake_server PRIVATE fogbot::transport fogbot::cli fogbot::opencv
                      fogbot::json fogbot::stats_json fogbot::warnings fogbot::root_include)
set_target_properties(fogbot_console_fake_server PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${PROJECT_BINARY_DIR}/tests)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(fogbot_console_fake_server PRIVATE -Wno-restrict -Wno-stringop-overflow)
endif()

find_program(FOGBOT_NODE node)
if(FOGBOT_NODE)
  add_test(NAME console.program
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/program_test.sh ${PROJECT_BINARY_DIR}/bin
                   ${PROJECT_BINARY_DIR}/tests ${PROJECT_SOURCE_DIR}/tests/console
                   ${CMAKE_CURRENT_BINARY_DIR}/program)
  set_tests_properties(console.program PROPERTIES
                       FIXTURES_REQUIRED console_mcap_reader
                       ENVIRONMENT "NODE_PATH=${PROJECT_BINARY_DIR}/mcap-reader/node_modules"
                       TIMEOUT 120 LABELS system)
endif()

find_program(FOGBOT_TMUX tmux)
if(FOGBOT_TMUX AND FOGBOT_NODE)
  add_test(NAME console.tmux
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tmux_test.sh ${PROJECT_BINARY_DIR}/bin
                   ${PROJECT_BINARY_DIR}/tests ${CMAKE_CURRENT_BINARY_DIR}/tmux)
  set_tests_properties(console.tmux PROPERTIES TIMEOUT 90 LABELS system)
endif()

fogbot_add_test(fogbot_console_app_tests
  SOURCES
    camera_feed_test.cpp
    console_config_test.cpp
    console_report_test.cpp
    message_records_test.cpp
    protocol_mapping_test.cpp
    recording_file_test.cpp
    session_publisher_test.cpp
  LIBS fogbot::console_app)

# Against the real programs, when this build has them (they are built by their own areas' targets).
if(TARGET fogbot-server AND TARGET fogbot-edge AND FOGBOT_NODE)
  add_test(NAME console.real_script
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/real_script_test.sh ${PROJECT_BINARY_DIR}/bin
                   ${CMAKE_CURRENT_BINARY_DIR}/real_script)
  set_tests_properties(console.real_script PROPERTIES TIMEOUT 120 LABELS system)
  add_test(NAME console.pickup_restart
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/pickup_restart_test.sh ${PROJECT_BINARY_DIR}/bin
                   ${CMAKE_CURRENT_BINARY_DIR}/pickup_restart)
  set_tests_properties(console.pickup_restart PROPERTIES TIMEOUT 180 LABELS system)
  add_test(NAME console.pickup_search
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/pickup_search_test.sh ${PROJECT_BINARY_DIR}/bin
                   ${CMAKE_CURRENT_BINARY_DIR}/pickup_search)
  set_tests_properties(console.pickup_search PROPERTIES TIMEOUT 300 LABELS system)
  if(FOGBOT_TMUX)
    add_test(NAME console.tmux_real
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tmux_test.sh ${PROJECT_BINARY_DIR}/bin
                     ${PROJECT_BINARY_DIR}/tests ${CMAKE_CURRENT_BINARY_DIR}/tmux_real real)
    set_tests_properties(console.tmux_real PROPERTIES TIMEOUT 120 LABELS system)
  endif()
endif()
