fogbot_add_test(fogbot_foxglove_tests
  SOURCES
    client_queue_test.cpp
    foxglove_hub_test.cpp
    ws_protocol_test.cpp
  LIBS fogbot::foxglove_core)
