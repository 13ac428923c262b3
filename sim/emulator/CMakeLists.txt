# The lightweight robot emulator of the fleet's load benchmarks (docs/fleet.md, "Scale"): pure, no
# sockets (the bench owns them), no ODE. Its recorded camera streams: frame_recording.hpp.
add_library(fogbot_robot_emulator emulated_robot.cpp frame_recording.cpp)
add_library(fogbot::robot_emulator ALIAS fogbot_robot_emulator)
target_link_libraries(fogbot_robot_emulator PUBLIC fogbot::protocol fogbot::root_include PRIVATE fogbot::warnings)
