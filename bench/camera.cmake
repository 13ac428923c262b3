# The camera renderer's benchmark (JSON on stdout): per-frame render time against a naive full-frame warp.
add_executable(fogbot-bench-camera ${CMAKE_CURRENT_LIST_DIR}/camera_render.cpp)
target_link_libraries(fogbot-bench-camera PRIVATE fogbot::sim_camera fogbot::stats fogbot::opencv fogbot::json
                      fogbot::warnings fogbot::root_include)
