# fogbot::console_core: the operator console's pure logic (no curses, no sockets, no clock).
add_library(fogbot_console_core
  action_feedback.cpp
  commands.cpp
  command_log.cpp
  half_block.cpp
  input_arbiter.cpp
  joystick.cpp
  keyboard.cpp
  link_stats.cpp
  mcap_writer.cpp
  pickup_tracking.cpp
  recording.cpp
  remote_teleop.cpp
  robot_listing.cpp
  script_parser.cpp
  script_player.cpp
  script_run.cpp
  session_channels.cpp
  session_records.cpp
  view.cpp
  view_quality.cpp)
add_library(fogbot::console_core ALIAS fogbot_console_core)
target_link_libraries(fogbot_console_core
  PUBLIC fogbot::root_include fogbot::json
  PRIVATE fogbot::stats fogbot::warnings)
# GCC 12 at -O3 reports false -Wrestrict / -Wstringop-overflow on std::string and
# std::vector<uint8_t> appends (GCC bugs 105329, 105651); they are silenced for this target only.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(fogbot_console_core PRIVATE -Wno-restrict -Wno-stringop-overflow)
endif()
