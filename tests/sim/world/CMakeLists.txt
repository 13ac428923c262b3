# Tests of World's parts (sim/world/), which speak ODE directly.
fogbot_add_test(fogbot_sim_world_parts_tests SOURCES world_parts_test.cpp LIBS fogbot_sim fogbot::ode)
