# fogbot::transport: the authenticated UDP endpoint (Boost.Asio) that every program uses.
add_library(fogbot_transport endpoint.cpp)
add_library(fogbot::transport ALIAS fogbot_transport)
target_link_libraries(fogbot_transport PUBLIC fogbot::protocol fogbot::asio PRIVATE fogbot::warnings)
