# fogbot-server: the relay, the camera ingest and the cloud IBVS controller.
#
# fogbot::server_core: the server's rules (sessions, relay, pickup sessions, detection mapping, ping
# schedule, report and trace records, the pickup checkpoint's codec in checkpoint/). Pure: no sockets,
# no Asio, no clock.
set(fogbot_checkpoint_sources
  robot_checkpoint.cpp checkpoint/unit_layout.cpp checkpoint/controller_layout.cpp checkpoint/session_layout.cpp
  checkpoint/roi_layout.cpp)
add_library(fogbot_server_core
  sessions.cpp relay.cpp pickup_session.cpp detection_mapping.cpp ping_schedule.cpp server_report.cpp ingress_policer.cpp
  server_trace.cpp robot_camera_config.cpp ${fogbot_checkpoint_sources})
add_library(fogbot::server_core ALIAS fogbot_server_core)
target_link_libraries(fogbot_server_core
  PUBLIC fogbot::protocol fogbot::vision fogbot::ibvs fogbot::json
  PRIVATE fogbot::stats_json fogbot::warnings)

# The fleet (docs/fleet.md): fogbot::cluster_core (pure), fogbot::nats_link and fogbot::fleet_link.
add_subdirectory(cluster)
# Detection workers (docs/fleet.md, "Detection workers"): fogbot::detect_core (pure), fogbot-detector.
add_subdirectory(detect)

# fogbot::server_node: the adapter (socket, ticks, camera ingest, view encoder) around the core.
add_library(fogbot_server_node server_node.cpp server_config.cpp camera_ingest.cpp view_encoder.cpp)
add_library(fogbot::server_node ALIAS fogbot_server_node)
target_link_libraries(fogbot_server_node
  PUBLIC fogbot::server_core fogbot::fleet_link fogbot::detect_core fogbot::transport fogbot::vision fogbot::ibvs fogbot::json
  PRIVATE fogbot::opencv fogbot::warnings)

add_executable(fogbot-server main.cpp)
target_link_libraries(fogbot-server PRIVATE fogbot::server_node fogbot::cli fogbot::json_lines fogbot::warnings)

if(FOGBOT_FUZZ)
  # The checkpoint decoder's libFuzzer target. It compiles the codec's sources itself (with the pickup
  # session and the ROI tracker, whose states it carries) instead of linking fogbot::server_core, so
  # that the bounded fuzz run builds neither the relay nor the vision pipeline. fogbot::ibvs (the
  # controller's states and time shifts) is instrumented too.
  add_executable(fogbot-fuzz-checkpoint fuzz/checkpoint_fuzz.cpp ${fogbot_checkpoint_sources} pickup_session.cpp
                 vision/roi_tracker.cpp)
  target_compile_options(fogbot-fuzz-checkpoint PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fogbot-fuzz-checkpoint PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fogbot-fuzz-checkpoint PRIVATE fogbot::ibvs fogbot::opencv fogbot::root_include
                        fogbot::warnings)
  target_compile_options(fogbot_ibvs PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endif()
