# fogbot-scenario: the harness. fogbot_scenario_report is pure (statistics, criteria, report);
# fogbot_scenario adds processes, proxies and the trial runner.
add_library(fogbot_scenario_report stats.cpp report.cpp process.cpp scripts.cpp)
add_library(fogbot::scenario_report ALIAS fogbot_scenario_report)
target_link_libraries(fogbot_scenario_report PUBLIC fogbot::root_include fogbot::json fogbot::stats
                      PRIVATE fogbot::warnings)

add_library(fogbot_scenario harness.cpp cli.cpp)
add_library(fogbot::scenario ALIAS fogbot_scenario)
target_link_libraries(fogbot_scenario PUBLIC fogbot_scenario_report fogbot::netsim PRIVATE fogbot::warnings)

add_executable(fogbot-scenario fogbot_scenario_main.cpp)
target_link_libraries(fogbot-scenario PRIVATE fogbot::scenario fogbot::warnings)
