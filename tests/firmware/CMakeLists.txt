# The serial link's C library, tested from C++: CRC, COBS, frames, the stream decoder, the payloads,
# the controller side, and fault injection on the byte stream.
fogbot_add_test(fogbot_link_tests
  SOURCES crc32c_test.cpp cobs_test.cpp frame_test.cpp messages_test.cpp controller_test.cpp
  LIBS fogbot::link)
target_compile_definitions(fogbot_link_tests PRIVATE FOGBOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET fogbot::serial_host)
  fogbot_add_test(fogbot_link_fault_tests SOURCES fault_injection_test.cpp LIBS fogbot::link fogbot::serial_host)
endif()

# No allocation, no OS, no libm: what the archive takes from outside itself.
add_test(NAME fogbot_link_symbols COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/link_symbols_test.sh $<TARGET_FILE:fogbot_link>)
set_tests_properties(fogbot_link_symbols PROPERTIES LABELS unit)
