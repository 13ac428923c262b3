# The live Foxglove view of a console session.
# fogbot::foxglove_core: the Foxglove WebSocket protocol's messages, each client's bounded queue and
# the clients' subscriptions (pure: no sockets, no clock).
add_library(fogbot_foxglove_core
  client_queue.cpp
  foxglove_hub.cpp
  ws_protocol.cpp)
add_library(fogbot::foxglove_core ALIAS fogbot_foxglove_core)
target_link_libraries(fogbot_foxglove_core
  PUBLIC fogbot::console_core fogbot::root_include fogbot::json
  PRIVATE fogbot::warnings)

# fogbot::foxglove_server: the WebSocket server around it (Boost.Beast, header-only in Boost 1.74).
add_library(fogbot_foxglove_server foxglove_server.cpp)
add_library(fogbot::foxglove_server ALIAS fogbot_foxglove_server)
target_link_libraries(fogbot_foxglove_server
  PUBLIC fogbot::foxglove_core fogbot::asio fogbot::json
  PRIVATE fogbot::warnings)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 false positives on std::string appends at -O3 (see console/core/CMakeLists.txt).
  target_compile_options(fogbot_foxglove_core PRIVATE -Wno-restrict -Wno-stringop-overflow)
  target_compile_options(fogbot_foxglove_server PRIVATE -Wno-restrict -Wno-stringop-overflow)
endif()
