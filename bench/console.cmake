# The console's benchmarks (JSON on stdout): build-dir/bin/fogbot_console_bench
add_executable(fogbot_console_bench ${CMAKE_CURRENT_LIST_DIR}/console_bench.cpp)
target_link_libraries(fogbot_console_bench PRIVATE fogbot::console_core fogbot::stats fogbot::json fogbot::warnings
                      fogbot::root_include)
