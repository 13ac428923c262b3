# Tests of the scenario harness itself (the end-to-end soak is added by the lead).
fogbot_add_test(scenario_report_test SOURCES scenario_report_test.cpp LIBS fogbot::scenario_report)
fogbot_add_test(scenario_process_test SOURCES scenario_process_test.cpp LIBS fogbot::scenario_report)
fogbot_add_test(scenario_fault_plan_test SOURCES scenario_fault_plan_test.cpp LIBS fogbot::scenario_report)
fogbot_add_test(scenario_trial_folder_test SOURCES scenario_trial_folder_test.cpp LIBS fogbot::scenario)
fogbot_add_test(scenario_attacks_test SOURCES scenario_attacks_test.cpp LIBS fogbot::scenario)
fogbot_add_test(scenario_accounting_test SOURCES scenario_accounting_test.cpp LIBS fogbot::scenario)
fogbot_add_test(scenario_cli_test SOURCES scenario_cli_test.cpp LIBS fogbot::scenario)
fogbot_add_test(scenario_harness_test SOURCES scenario_harness_test.cpp LIBS fogbot::scenario)
fogbot_add_test(scenario_fleet_commands_test SOURCES scenario_fleet_commands_test.cpp LIBS fogbot::scenario_report)

# The bounded CI soak (about 10 minutes of wall time on 2 cores): the whole system through the real
# programs under impaired networks and faults. fogbot-scenario fails a run on any fall, crash, stop
# not honoured within its bound, unexplained rejected datagram, or memory that keeps growing.
# Each run writes its JSON report and table into the build tree (tests/soak/).
set(FOGBOT_SOAK_BIN ${PROJECT_BINARY_DIR}/bin)
set(FOGBOT_SOAK_OUT ${CMAKE_CURRENT_BINARY_DIR})
function(fogbot_soak name)
  add_test(NAME soak_${name}
           COMMAND ${FOGBOT_SOAK_BIN}/fogbot-scenario ${ARGN} --bin-dir ${FOGBOT_SOAK_BIN}
                   --work-dir ${FOGBOT_SOAK_OUT}/${name} --report ${FOGBOT_SOAK_OUT}/${name}.json
                   --table ${FOGBOT_SOAK_OUT}/${name}.txt)
  set_tests_properties(soak_${name} PROPERTIES LABELS soak RUN_SERIAL TRUE TIMEOUT 900)
endfunction()
fogbot_soak(static_lte --scenario static --profile lte --trials 8 --jobs 2 --seed 11 --base-port 24200)
# A person carrying the box, walking a seeded path from up to 6 m away (about 45 s a trial).
fogbot_soak(carrier_lte_bad --scenario carrier --profile lte-bad --trials 3 --jobs 3 --seed 16 --base-port 24600)
fogbot_soak(static_lte_bad --scenario static --profile lte-bad --trials 8 --jobs 2 --seed 15 --base-port 24300)
fogbot_soak(teleop_lte_bad --scenario teleop --profile lte-bad --trials 4 --jobs 2 --seed 13 --base-port 24400)
fogbot_soak(faults_lte --scenario faults --profile lte --trials 1 --jobs 1 --seed 14 --base-port 24500)
# The long drive under lte-bad with every fault injected, its timeline stretched twice (about 70 s).
fogbot_soak(faults_lte_bad --scenario faults --profile lte-bad --trials 1 --jobs 1 --seed 17 --time-scale 2
            --base-port 24700)
