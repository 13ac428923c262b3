# The serial link's C library, tested from C++: CRC, COBS, frames, the stream decoder, the payloads,
# the controller side, and fault injection on the byte stream.
fogbot_add_test(fogbot_link_tests
  SOURCES crc32c_test.cpp cobs_test.cpp frame_test.cpp messages_test.cpp controller_test.cpp
  LIBS fogbot::link)
if(TARGET fogbot::serial_host)
  fogbot_add_test(fogbot_link_fault_tests SOURCES fault_injection_test.cpp LIBS fogbot::link fogbot::serial_host)
endif()
