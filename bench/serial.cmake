# The serial balancer link against the UDP one (JSON on stdout). Included from bench/CMakeLists.txt.
if(TARGET fogbot::edge_node AND TARGET fogbot::serial_host)
  add_executable(fogbot-bench-serial-link ${CMAKE_CURRENT_LIST_DIR}/serial_link.cpp)
  target_link_libraries(fogbot-bench-serial-link PRIVATE fogbot::edge_node fogbot::serial_host fogbot::link
                        fogbot::stats_json fogbot::warnings)
endif()
