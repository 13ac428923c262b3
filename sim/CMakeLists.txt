# The simulated robot. fogbot_balance: the pure low-level controller (Eigen only). fogbot_sim: the ODE
# world around it (World in world.cpp, its parts in world/), the carrier and the scene runner.
# fogbot-sim: the command-line program.
add_library(fogbot_balance
  kinematics.cpp
  balance_law.cpp
  lqr.cpp
  arm_motion.cpp)
add_library(fogbot::balance ALIAS fogbot_balance)
target_link_libraries(fogbot_balance
  PUBLIC fogbot::root_include Eigen3::Eigen
  PRIVATE fogbot::warnings)

add_library(fogbot_sim
  carrier.cpp
  scene_config.cpp
  world.cpp
  world/ode_scene.cpp
  world/servos.cpp
  world/contacts.cpp
  world/sensor_model.cpp
  world/grasp_aid.cpp
  world/carried_box.cpp
  world/faults.cpp
  world/ground_truth.cpp
  world/renderer_views.cpp
  scene_runner.cpp)
add_library(fogbot::sim ALIAS fogbot_sim)
target_link_libraries(fogbot_sim
  PUBLIC fogbot_balance fogbot::sim_camera fogbot::root_include Eigen3::Eigen
  PRIVATE fogbot::ode fogbot::json fogbot::warnings)

add_executable(fogbot-sim app/main.cpp)
target_link_libraries(fogbot-sim PRIVATE fogbot_sim fogbot::cli fogbot::warnings)
