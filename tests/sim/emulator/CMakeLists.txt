fogbot_add_test(fogbot_robot_emulator_tests SOURCES emulated_robot_test.cpp frame_recording_test.cpp frame_stream_test.cpp
  LIBS fogbot::robot_emulator)
