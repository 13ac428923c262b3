# fogbot::ibvs: the cloud IBVS pickup controller. Pure logic on Eigen: no clock, no sockets, no OpenCV.
add_library(fogbot_ibvs
  geometry.cpp interaction.cpp gain_schedule.cpp kalman.cpp motion_history.cpp
  pickup_phase.cpp pickup_config.cpp reverse_by_odometry.cpp target_estimator.cpp three_phase_law.cpp
  grasp_supervisor.cpp tag_search.cpp pickup_controller.cpp pickup_controller_state.cpp)
add_library(fogbot::ibvs ALIAS fogbot_ibvs)
target_link_libraries(fogbot_ibvs PUBLIC fogbot::root_include Eigen3::Eigen PRIVATE fogbot::warnings)
