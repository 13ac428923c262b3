# fogbot::vision: the server's camera pipeline (JPEG decode, AprilTag detection, ROI tracking, worker).
add_library(fogbot_vision
  detector_config.cpp
  tag_detector.cpp
  roi_tracker.cpp
  jpeg_probe.cpp
  frame_pipeline.cpp
  detection_worker.cpp
  thread_priority.cpp
  corner_undistortion.cpp)
add_library(fogbot::vision ALIAS fogbot_vision)
target_link_libraries(fogbot_vision
  PUBLIC fogbot::opencv fogbot::root_include fogbot::camera_model Threads::Threads
  PRIVATE fogbot::opencv_calib3d
  PRIVATE fogbot::apriltag fogbot::warnings)
