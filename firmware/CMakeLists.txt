# fogbot::link: the serial link's portable C99 library (docs/balancer_link.md, "The serial link"), the
# one implementation of its framing: firmware links it, and so do fogbot-edge's serial backend and the
# host emulator. Built as strict C99 with its own warnings (the project's are C++ ones); it may use
# nothing but memcpy and memset from the C library, which tests/firmware checks on the archive.
add_library(fogbot_link STATIC
  fogbot_link/src/crc32c.c
  fogbot_link/src/cobs.c
  fogbot_link/src/frame.c
  fogbot_link/src/decoder.c
  fogbot_link/src/messages.c
  fogbot_link/src/controller.c)
add_library(fogbot::link ALIAS fogbot_link)
target_include_directories(fogbot_link PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fogbot_link/include)
set_target_properties(fogbot_link PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
# -Wdouble-promotion: the library does float arithmetic only, so any double on the way is a mistake.
target_compile_options(fogbot_link PRIVATE
  -Wall -Wextra -Werror -pedantic -Wshadow -Wconversion -Wdouble-promotion -Wstrict-prototypes
  -Wmissing-prototypes -Wcast-qual)

# firmware/examples/ is for a board's own toolchain and is not built here.

if(FOGBOT_FUZZ)
  target_compile_options(fogbot_link PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  add_executable(fogbot-fuzz-link-decode fuzz/link_decode_fuzz.cpp)
  target_compile_options(fogbot-fuzz-link-decode PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fogbot-fuzz-link-decode PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fogbot-fuzz-link-decode PRIVATE fogbot::link fogbot::warnings)
endif()
