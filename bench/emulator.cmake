# Recorded camera streams for the emulated robots of the fleet benches (sim/emulator/frame_recording.hpp,
# docs/fleet.md "Recorded frames"): fogbot-record-frames renders one with the simulated camera, and the
# build records the benches' default, data/approach_30.fbrec (the target fogbot-recorded-frames).
if(TARGET fogbot::sim_camera AND TARGET fogbot::robot_emulator)
  add_executable(fogbot-record-frames ${CMAKE_CURRENT_LIST_DIR}/record_frames.cpp
                 ${CMAKE_CURRENT_LIST_DIR}/../tests/server/vision/vision_scene.cpp)
  target_link_libraries(fogbot-record-frames PRIVATE fogbot::robot_emulator fogbot::sim_camera fogbot::opencv fogbot::cli
                        fogbot::json fogbot::warnings fogbot::root_include)
  set(FOGBOT_RECORDING ${PROJECT_BINARY_DIR}/data/approach_30.fbrec)
  add_custom_command(OUTPUT ${FOGBOT_RECORDING}
                     COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/data
                     COMMAND fogbot-record-frames --out ${FOGBOT_RECORDING} --frames 30 --quality 80 --rate-hz 15
                     DEPENDS fogbot-record-frames
                     COMMENT "Recording the fleet benches' camera stream")
  add_custom_target(fogbot-recorded-frames DEPENDS ${FOGBOT_RECORDING})
endif()
