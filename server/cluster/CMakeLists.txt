# The relay node's part of the fleet (docs/fleet.md).
#
# fogbot::cluster_core: the fleet's rules (attach registry, remote routes, node clocks, fleet list,
# checkpoint policy, the signed bucket values, the key-value queue, the configuration). Pure: no
# NATS, no sockets, no clock.
add_library(fogbot_cluster_core
  cluster_config.cpp signed_record.cpp attach_registry.cpp node_clocks.cpp remote_routes.cpp fleet_list.cpp
  checkpoint_policy.cpp kv_queue.cpp)
add_library(fogbot::cluster_core ALIAS fogbot_cluster_core)
target_link_libraries(fogbot_cluster_core PUBLIC fogbot::server_core fogbot::protocol PRIVATE fogbot::sodium fogbot::warnings)

# fogbot::nats_link: the cnats adapter (connection, publishes, subscriptions, key-value threads).
add_library(fogbot_nats_link nats_link.cpp nats_kv_worker.cpp)
add_library(fogbot::nats_link ALIAS fogbot_nats_link)
target_link_libraries(fogbot_nats_link PUBLIC fogbot::cluster_core fogbot::asio PRIVATE fogbot::nats fogbot::warnings)

# fogbot::fleet_link: the composition on the network thread, and the report's "cluster" section.
add_library(fogbot_fleet_link fleet_link.cpp fleet_link_store.cpp fleet_report.cpp)
add_library(fogbot::fleet_link ALIAS fogbot_fleet_link)
target_link_libraries(fogbot_fleet_link PUBLIC fogbot::cluster_core fogbot::nats_link fogbot::json
                      PRIVATE fogbot::detect_core fogbot::stats_json fogbot::warnings)
