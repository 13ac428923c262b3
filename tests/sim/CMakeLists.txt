# Tests of the simulated robot. tests/sim/camera/ belongs to the camera renderer and is its own area.
fogbot_add_test(fogbot_balance_tests
  SOURCES kinematics_test.cpp balance_law_test.cpp lqr_test.cpp arm_motion_test.cpp
  LIBS fogbot_balance)
fogbot_add_test(fogbot_sim_world_tests
  SOURCES carrier_test.cpp scene_geometry_test.cpp world_config_test.cpp world_balance_test.cpp world_grasp_test.cpp
          scenes_test.cpp
  LIBS fogbot_sim fogbot_sim_scenes)

# The world's behaviour fingerprint (world_trace.hpp): a library for the tests and fogbot-sim-trace,
# the tool that prints it to compare two builds.
add_library(fogbot_sim_trace STATIC world_trace.cpp)
target_link_libraries(fogbot_sim_trace PUBLIC fogbot_sim PRIVATE fogbot::warnings fogbot::root_include)
add_executable(fogbot-sim-trace world_trace_main.cpp)
target_link_libraries(fogbot-sim-trace PRIVATE fogbot_sim_trace fogbot::cli fogbot::warnings fogbot::root_include)
set_target_properties(fogbot-sim-trace PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
fogbot_add_test(fogbot_sim_trace_tests SOURCES world_trace_test.cpp LIBS fogbot_sim_trace)
add_subdirectory(world)

# fogbot-sim's and fogbot-netem's refusals of bad values and paths, through the real programs.
add_test(NAME sim_programs_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/programs_cli_test.sh ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(sim_programs_cli PROPERTIES LABELS system TIMEOUT 60)
