# Tests of the simulated robot. tests/sim/camera/ belongs to the camera renderer and is its own area.
fogbot_add_test(fogbot_balance_tests
  SOURCES kinematics_test.cpp balance_law_test.cpp arm_motion_test.cpp
  LIBS fogbot_balance)
fogbot_add_test(fogbot_sim_world_tests
  SOURCES carrier_test.cpp world_config_test.cpp world_balance_test.cpp world_grasp_test.cpp
  LIBS fogbot_sim)
