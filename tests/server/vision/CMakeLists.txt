# Tests of fogbot::vision. Frames and their ground truth come from the simulated camera (test-only
# dependency on fogbot::sim_camera), so that every area measures against the same renderer.
fogbot_add_test(fogbot_vision_unit_tests
  SOURCES detector_config_test.cpp roi_tracker_test.cpp jpeg_probe_test.cpp latest_slot_test.cpp
          thread_priority_test.cpp
  LIBS fogbot::vision)

if(TARGET fogbot::sim_camera)
  fogbot_add_test(fogbot_vision_detection_tests
    SOURCES vision_scene.cpp tag_detector_test.cpp frame_pipeline_test.cpp detection_worker_test.cpp
            undistortion_test.cpp
    LIBS fogbot::vision fogbot::sim_camera fogbot::opencv)
endif()
