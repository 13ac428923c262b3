fogbot_add_test(fogbot_robot_emulator_tests SOURCES emulated_robot_test.cpp frame_recording_test.cpp frame_stream_test.cpp
  LIBS fogbot::robot_emulator)

# fogbot-record-frames and the benches' refusals of a bad recording, through the programs (the bench
# targets are made after the tests: the test runs when they were built, bench/emulator.cmake).
if(FOGBOT_AREAS STREQUAL "all" OR "bench" IN_LIST FOGBOT_AREAS)
  add_test(NAME emulator_recording_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/recording_cli_test.sh ${PROJECT_BINARY_DIR}/bin)
  set_tests_properties(emulator_recording_cli PROPERTIES LABELS system TIMEOUT 60)
endif()
