# edgecore benchmarks (JSON on stdout). Included from bench/CMakeLists.txt.
add_executable(fogbot-bench-stop-latency
  ${CMAKE_CURRENT_LIST_DIR}/edgecore_stop_latency.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stop_latency_calibration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stop_latency_oracle.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stop_latency_sim.cpp)
target_link_libraries(fogbot-bench-stop-latency PRIVATE
  fogbot::edge_core fogbot::netsim_model fogbot::protocol fogbot::stats fogbot::json fogbot::warnings
  fogbot::root_include)
