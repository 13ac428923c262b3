fogbot_add_test(fogbot_sim_camera_tests
  SOURCES geometry_test.cpp paint_order_test.cpp projection_test.cpp renderer_test.cpp renderer_detection_test.cpp
          renderer_realism_test.cpp
  LIBS fogbot::sim_camera fogbot::apriltag)
