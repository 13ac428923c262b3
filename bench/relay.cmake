if(TARGET fogbot::server_node AND TARGET fogbot::sim_camera)
  add_executable(fogbot-bench-relay ${CMAKE_CURRENT_SOURCE_DIR}/relay_latency.cpp)
  target_link_libraries(fogbot-bench-relay PRIVATE fogbot::server_node fogbot::stats_json fogbot::sim_camera
                        fogbot::opencv fogbot::warnings)
endif()
