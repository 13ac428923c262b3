# The impairment model (pure: no sockets, no clock) and the Asio UDP proxy built on it.
add_library(fogbot_netsim_model profile.cpp impairment.cpp)
add_library(fogbot::netsim_model ALIAS fogbot_netsim_model)
target_link_libraries(fogbot_netsim_model PUBLIC fogbot::root_include PRIVATE fogbot::warnings)

add_library(fogbot_netsim udp_proxy.cpp)
add_library(fogbot::netsim ALIAS fogbot_netsim)
target_link_libraries(fogbot_netsim PUBLIC fogbot::netsim_model fogbot::asio fogbot::root_include
                      PRIVATE fogbot::json fogbot::warnings)

# fogbot-netem: the proxy as a program; its command line is a library of its own so that tests parse it.
add_library(fogbot_netem_cli netem_cli.cpp)
add_library(fogbot::netem_cli ALIAS fogbot_netem_cli)
target_link_libraries(fogbot_netem_cli PUBLIC fogbot::netsim fogbot::cli PRIVATE fogbot::warnings)

add_executable(fogbot-netem fogbot_netem_main.cpp)
target_link_libraries(fogbot-netem PRIVATE fogbot::netem_cli fogbot::warnings)
