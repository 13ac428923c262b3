# edgecore benchmarks (JSON on stdout). Included from bench/CMakeLists.txt.
add_executable(fogbot-bench-stop-latency ${CMAKE_CURRENT_LIST_DIR}/edgecore_stop_latency.cpp)
target_link_libraries(fogbot-bench-stop-latency PRIVATE
  fogbot::edge_core fogbot::netsim_model fogbot::stats fogbot::json fogbot::warnings fogbot::root_include)
