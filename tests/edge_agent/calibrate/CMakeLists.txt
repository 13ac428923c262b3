# Calibration from chessboards the simulated camera renders through a known distorting lens.
if(TARGET fogbot::sim_camera)
  fogbot_add_test(fogbot_calibration_tests SOURCES calibration_test.cpp
    LIBS fogbot::calibration fogbot::sim_camera fogbot::opencv)
endif()
