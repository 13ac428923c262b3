# fogbot-calibrate: a camera's intrinsics and distortion from chessboard views (OpenCV calib3d).
# fogbot::calibration holds the calibration itself, for the program and its test.
add_library(fogbot_calibration calibration.cpp)
add_library(fogbot::calibration ALIAS fogbot_calibration)
target_link_libraries(fogbot_calibration
  PUBLIC fogbot::root_include fogbot::opencv fogbot::camera_model
  PRIVATE fogbot::opencv_calib3d fogbot::warnings)

add_executable(fogbot-calibrate main.cpp)
target_link_libraries(fogbot-calibrate
  PRIVATE fogbot::calibration fogbot::camera_model_file fogbot::cli fogbot::json fogbot::opencv fogbot::warnings)
