fogbot_add_test(netsim_model_test SOURCES profile_test.cpp impairment_test.cpp LIBS fogbot::netsim_model)
fogbot_add_test(netsim_proxy_test SOURCES udp_proxy_test.cpp netem_cli_test.cpp LIBS fogbot::netsim fogbot::netem_cli)
