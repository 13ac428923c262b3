# The serial link on a host: faults on its byte stream (pure), pseudo-terminal pairs, and
# fogbot-serial-emulator, the firmware library and the simulated robot behind a pty
# (docs/balancer_link.md, "The serial link").
add_library(fogbot_serial_faults byte_stream_faults.cpp)
add_library(fogbot::serial_faults ALIAS fogbot_serial_faults)
target_link_libraries(fogbot_serial_faults PUBLIC fogbot::root_include PRIVATE fogbot::warnings)

add_library(fogbot_serial_emulator pseudo_terminal.cpp serial_emulator.cpp)
add_library(fogbot::serial_emulator ALIAS fogbot_serial_emulator)
target_link_libraries(fogbot_serial_emulator
  PUBLIC fogbot::sim fogbot::link fogbot::serial_faults fogbot::transport fogbot::json
  PRIVATE fogbot::warnings)

add_executable(fogbot-serial-emulator serial_emulator_main.cpp)
target_link_libraries(fogbot-serial-emulator PRIVATE fogbot::serial_emulator fogbot::sim_scenes fogbot::cli fogbot::warnings)
