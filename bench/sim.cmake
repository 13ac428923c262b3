# Benchmarks of the simulated robot (sim/). Included by bench/CMakeLists.txt.
add_executable(fogbot-bench-sim-rtf ${CMAKE_CURRENT_LIST_DIR}/sim_realtime_factor.cpp)
target_link_libraries(fogbot-bench-sim-rtf PRIVATE fogbot_sim fogbot::stats fogbot::ode fogbot::json fogbot::warnings)

add_executable(fogbot-bench-stop-rest ${CMAKE_CURRENT_LIST_DIR}/stop_rest.cpp)
target_link_libraries(fogbot-bench-stop-rest PRIVATE fogbot_sim fogbot::stats fogbot::json fogbot::warnings)

add_executable(fogbot-bench-steep-grasp ${CMAKE_CURRENT_LIST_DIR}/steep_grasp.cpp)
target_link_libraries(fogbot-bench-steep-grasp PRIVATE fogbot_sim fogbot::json fogbot::warnings)
