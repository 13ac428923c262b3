# The stop bench's yardsticks (bench/stop_latency_oracle.*) and its replay of packet fates through the
# core (bench/stop_latency_sim.*), built from the bench's sources.
fogbot_add_test(fogbot_bench_stop_latency_tests
  SOURCES
    stop_latency_oracle_test.cpp
    ${PROJECT_SOURCE_DIR}/bench/stop_latency_oracle.cpp
    ${PROJECT_SOURCE_DIR}/bench/stop_latency_sim.cpp
  LIBS fogbot::edge_core fogbot::netsim_model fogbot::stats)
