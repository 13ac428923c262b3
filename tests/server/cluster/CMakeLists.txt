# Tests of the fleet (docs/fleet.md). The pure parts (fogbot::cluster_core) are unit tests; the NATS
# link and the relay nodes run against a real three-server NATS cluster with JetStream on loopback
# (scenario/nats_cluster.hpp) and are system tests, one at a time.
fogbot_add_test(fogbot_cluster_unit_tests
  SOURCES cluster_config_test.cpp signed_record_test.cpp attach_registry_test.cpp node_clocks_test.cpp
          remote_routes_test.cpp fleet_list_test.cpp checkpoint_policy_test.cpp kv_queue_test.cpp
  LIBS fogbot::cluster_core)
