# The camera stream against the commands on a capped link, through the real programs (docs/camera.md).
if(TARGET fogbot::scenario AND TARGET fogbot::netsim AND TARGET fogbot-server AND TARGET fogbot-edge)
  add_executable(fogbot-bench-stream ${CMAKE_CURRENT_SOURCE_DIR}/stream_priority.cpp)
  target_link_libraries(fogbot-bench-stream PRIVATE fogbot::scenario fogbot::netsim fogbot::transport fogbot::stats_json
                        fogbot::json fogbot::warnings)
  target_compile_definitions(fogbot-bench-stream PRIVATE FOGBOT_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
  add_dependencies(fogbot-bench-stream fogbot-server fogbot-edge)
endif()
