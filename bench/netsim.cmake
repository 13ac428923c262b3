# netsim benchmarks (JSON on stdout), included by bench/CMakeLists.txt.
add_executable(netsim_impairment_bench ${CMAKE_CURRENT_LIST_DIR}/netsim_impairment.cpp)
target_link_libraries(netsim_impairment_bench PRIVATE fogbot::netsim_model fogbot::stats fogbot::json fogbot::warnings
                      fogbot::root_include)

add_executable(netsim_proxy_bench ${CMAKE_CURRENT_LIST_DIR}/netsim_proxy.cpp)
target_link_libraries(netsim_proxy_bench PRIVATE fogbot::netsim fogbot::stats fogbot::json fogbot::warnings
                      fogbot::root_include)
