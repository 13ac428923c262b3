if(TARGET fogbot::server_core)
  add_executable(fogbot-bench-policer ${CMAKE_CURRENT_SOURCE_DIR}/ingress_policer.cpp)
  target_link_libraries(fogbot-bench-policer PRIVATE fogbot::server_core fogbot::warnings)
endif()
