# fogbot-scenario: the harness. fogbot_scenario_report is the part without sockets or a trial
# clock (scenarios, fault plans, statistics, criteria, report, console scripts, child processes, the
# fleet's command lines);
# fogbot_scenario adds the trial's folder, network, processes, attacks and accounting, the trial
# runner and the command line.
add_library(fogbot_scenario_report scenario_kind.cpp fault_plan.cpp stats.cpp report.cpp process.cpp scripts.cpp
            fleet_commands.cpp)
add_library(fogbot::scenario_report ALIAS fogbot_scenario_report)
target_link_libraries(fogbot_scenario_report PUBLIC fogbot::root_include fogbot::json fogbot::stats
                      PRIVATE fogbot::warnings)

add_library(fogbot_scenario harness_config.cpp trial_log.cpp trial_folder.cpp trial_network.cpp
            trial_processes.cpp attacks.cpp trial_accounting.cpp harness.cpp cli.cpp)
add_library(fogbot::scenario ALIAS fogbot_scenario)
target_link_libraries(fogbot_scenario PUBLIC fogbot_scenario_report fogbot::netsim
                      PRIVATE fogbot::cli fogbot::warnings)

# fogbot::nats_cluster: a NATS cluster with JetStream on loopback (nats-server processes), for the
# fleet's system tests, the failover scenario and the fleet benchmarks.
add_library(fogbot_nats_cluster nats_cluster.cpp)
add_library(fogbot::nats_cluster ALIAS fogbot_nats_cluster)
target_link_libraries(fogbot_nats_cluster PUBLIC fogbot_scenario PRIVATE fogbot::warnings)

add_executable(fogbot-scenario fogbot_scenario_main.cpp)
target_link_libraries(fogbot-scenario PRIVATE fogbot::scenario fogbot::warnings)
