# Camera frame delivery through the impairment model into the assembler (JSON on stdout).
if(TARGET fogbot::protocol AND TARGET fogbot::netsim_model)
  add_executable(fogbot-bench-frames ${CMAKE_CURRENT_SOURCE_DIR}/frame_delivery.cpp)
  target_link_libraries(fogbot-bench-frames PRIVATE fogbot::protocol fogbot::netsim_model fogbot::stats
                        fogbot::json fogbot::warnings fogbot::root_include)
endif()
