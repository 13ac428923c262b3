# fogbot::transport: the authenticated UDP endpoint (Boost.Asio) that every program uses, and the
# fixed-rate tick every program's loop runs on.
add_library(fogbot_transport endpoint.cpp fixed_tick.cpp relay_nodes.cpp)
add_library(fogbot::transport ALIAS fogbot_transport)
target_link_libraries(fogbot_transport PUBLIC fogbot::protocol fogbot::tick_schedule fogbot::asio PRIVATE fogbot::warnings)
