# The serial link on a host (docs/balancer_link.md, "The serial link"). fogbot::serial_host: a serial
# line without the hardware, for tests, the benchmark and the emulator: pseudo-terminal pairs, and
# seeded faults on a byte stream (pure). fogbot-serial-emulator: the firmware library and the
# simulated robot behind a pty.
add_library(fogbot_serial_host pseudo_terminal.cpp byte_stream_faults.cpp)
add_library(fogbot::serial_host ALIAS fogbot_serial_host)
target_link_libraries(fogbot_serial_host PUBLIC fogbot::root_include PRIVATE fogbot::warnings)

add_library(fogbot_serial_emulator serial_emulator.cpp)
add_library(fogbot::serial_emulator ALIAS fogbot_serial_emulator)
target_link_libraries(fogbot_serial_emulator
  PUBLIC fogbot::sim fogbot::link fogbot::serial_host fogbot::transport fogbot::json
  PRIVATE fogbot::warnings)

add_executable(fogbot-serial-emulator serial_emulator_main.cpp)
target_link_libraries(fogbot-serial-emulator PRIVATE fogbot::serial_emulator fogbot::sim_scenes fogbot::cli fogbot::warnings)
