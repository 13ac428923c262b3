# The simulated phone camera: OpenCV rendering of the tagged box scene (no ODE).
add_library(fogbot_sim_camera
  renderer.cpp
  background.cpp
  geometry.cpp
  painter.cpp
  paint_order.cpp
  surface_canvas.cpp
  tag_warp.cpp
  tag_texture.cpp
  plane_warp.cpp
  board_warp.cpp
  lens_effects.cpp
  camera_realism.cpp)
add_library(fogbot::sim_camera ALIAS fogbot_sim_camera)
target_link_libraries(fogbot_sim_camera
  PUBLIC fogbot::root_include fogbot::opencv Eigen3::Eigen fogbot::camera_model
  PRIVATE fogbot::apriltag fogbot::warnings)
