# fogbot-console: the operator console program (ncurses screen, terminal input, Linux joystick,
# network link) over fogbot::console_core.
# The half-block camera view needs the wide-character curses (UTF-8); Debian ships it beside the
# narrow one that fogbot::curses names.
find_library(FOGBOT_NCURSESW ncursesw REQUIRED)
find_path(FOGBOT_NCURSESW_INCLUDE ncursesw/curses.h REQUIRED)

add_subdirectory(foxglove)

add_library(fogbot_console_app
  camera_feed.cpp
  console_app.cpp
  console_config.cpp
  console_report.cpp
  joystick_source.cpp
  message_records.cpp
  protocol_mapping.cpp
  recording_file.cpp
  screen.cpp
  session_publisher.cpp)
add_library(fogbot::console_app ALIAS fogbot_console_app)
target_include_directories(fogbot_console_app SYSTEM PRIVATE ${FOGBOT_NCURSESW_INCLUDE})
target_compile_definitions(fogbot_console_app PRIVATE NCURSES_WIDECHAR=1)
target_link_libraries(fogbot_console_app
  PUBLIC fogbot::console_core fogbot::foxglove_server fogbot::transport fogbot::opencv fogbot::json
  PRIVATE ${FOGBOT_NCURSESW} fogbot::warnings)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 false positives on std::string appends at -O3 (see console/core/CMakeLists.txt).
  target_compile_options(fogbot_console_app PRIVATE -Wno-restrict -Wno-stringop-overflow)
endif()

add_executable(fogbot-console main.cpp)
target_link_libraries(fogbot-console PRIVATE fogbot::console_app fogbot::cli fogbot::warnings)
