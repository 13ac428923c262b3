fogbot_add_test(fogbot_ibvs_tests
  SOURCES interaction_test.cpp gain_schedule_test.cpp kalman_test.cpp geometry_test.cpp
          pickup_config_test.cpp target_estimator_test.cpp three_phase_law_test.cpp
          grasp_supervisor_test.cpp tag_search_test.cpp
          pickup_controller_test.cpp pickup_controller_search_test.cpp pickup_controller_scan_test.cpp pickup_controller_grasp_test.cpp
          pickup_controller_state_test.cpp
          closed_loop_test.cpp
  LIBS fogbot::ibvs)

# The allocation test compiles the library's sources itself with EIGEN_RUNTIME_NO_MALLOC, so that the
# flag never reaches other users of fogbot::ibvs.
get_target_property(fogbot_ibvs_sources fogbot_ibvs SOURCES)
get_target_property(fogbot_ibvs_dir fogbot_ibvs SOURCE_DIR)
list(TRANSFORM fogbot_ibvs_sources PREPEND ${fogbot_ibvs_dir}/)
fogbot_add_test(fogbot_ibvs_alloc_tests SOURCES alloc_test.cpp ${fogbot_ibvs_sources} LIBS Eigen3::Eigen fogbot::camera_model)
target_compile_definitions(fogbot_ibvs_alloc_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)
