# fogbot-server: the relay, the camera ingest and the cloud IBVS controller.
add_library(fogbot_server_node server_node.cpp sessions.cpp view_encoder.cpp)
add_library(fogbot::server_node ALIAS fogbot_server_node)
target_link_libraries(fogbot_server_node
  PUBLIC fogbot::transport fogbot::vision fogbot::ibvs fogbot::json
  PRIVATE fogbot::stats_json fogbot::opencv fogbot::warnings)

add_executable(fogbot-server main.cpp)
target_link_libraries(fogbot-server PRIVATE fogbot::server_node fogbot::json_lines fogbot::warnings)
