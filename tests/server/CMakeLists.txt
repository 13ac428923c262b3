# Tests of fogbot::server_node's pure parts (server/vision and server/ibvs have their own areas).
fogbot_add_test(fogbot_server_unit_tests SOURCES sessions_test.cpp LIBS fogbot::server_node)
