# fogbot-edge: the robot command unit program, its balancer backends and network adapter.
add_library(fogbot_edge_node edge_node.cpp stop_meter.cpp sim_balancer.cpp udp_balancer.cpp jpeg_encoder.cpp)
add_library(fogbot::edge_node ALIAS fogbot_edge_node)
target_link_libraries(fogbot_edge_node
  PUBLIC fogbot::edge_core fogbot::transport fogbot::sim_scenes fogbot::json
  PRIVATE fogbot::stats_json fogbot::opencv fogbot::warnings)

add_executable(fogbot-edge main.cpp)
target_link_libraries(fogbot-edge PRIVATE fogbot::edge_node fogbot::json_lines fogbot::warnings)
