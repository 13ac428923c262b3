# fogbot-edge: the robot command unit program, its balancer backends and network adapter.
# fogbot::edge_wire: the pure mapping between the edge core and the wire (enumerations, telemetry).
add_library(fogbot_edge_wire wire_mapping.cpp telemetry.cpp)
add_library(fogbot::edge_wire ALIAS fogbot_edge_wire)
target_link_libraries(fogbot_edge_wire PUBLIC fogbot::edge_core fogbot::protocol PRIVATE fogbot::warnings)

add_library(fogbot_edge_node
  edge_node.cpp edge_report.cpp edge_trace.cpp stop_meter.cpp box_clear_record.cpp path_at_limit.cpp sim_balancer.cpp udp_balancer.cpp
  serial_device.cpp serial_link_health.cpp serial_wire.cpp serial_balancer.cpp jpeg_encoder.cpp edge_program.cpp
  camera_capture.cpp camera_info_sender.cpp edge_camera_options.cpp)
add_library(fogbot::edge_node ALIAS fogbot_edge_node)
target_link_libraries(fogbot_edge_node
  PUBLIC fogbot::edge_core fogbot::edge_wire fogbot::transport fogbot::sim_scenes fogbot::json fogbot::cli
         fogbot::json_lines fogbot::link fogbot::camera_model_file
  PRIVATE fogbot::stats_json fogbot::opencv fogbot::warnings)

add_executable(fogbot-edge main.cpp)
target_link_libraries(fogbot-edge PRIVATE fogbot::edge_node fogbot::warnings)
