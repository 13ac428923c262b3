fogbot_add_test(transport_test SOURCES endpoint_test.cpp lifetime_test.cpp relay_nodes_test.cpp LIBS fogbot::transport)
