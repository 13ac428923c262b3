# Vision benchmarks (owner: vision). Frames come from the simulated camera, so the benchmark is only
# built when fogbot::sim_camera exists.
if(TARGET fogbot::sim_camera)
  add_executable(fogbot-bench-vision
    ${CMAKE_CURRENT_LIST_DIR}/vision_pipeline.cpp
    ${CMAKE_CURRENT_LIST_DIR}/vision_effects.cpp
    ${CMAKE_CURRENT_LIST_DIR}/../tests/server/vision/vision_scene.cpp)
  target_link_libraries(fogbot-bench-vision PRIVATE fogbot::vision fogbot::stats fogbot::sim_camera fogbot::opencv
                        fogbot::json fogbot::warnings fogbot::root_include)
endif()
