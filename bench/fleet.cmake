# The relay fleet's benchmarks (docs/fleet.md): they start nats-server and fogbot-server relay nodes
# as child processes (scenario/fleet_commands.hpp), so they need the programs of this build.
if(TARGET fogbot::scenario AND TARGET fogbot-server AND TARGET fogbot-edge)
  add_executable(fogbot-bench-fleet-latency ${CMAKE_CURRENT_SOURCE_DIR}/fleet_latency.cpp)
  add_executable(fogbot-bench-failover ${CMAKE_CURRENT_SOURCE_DIR}/failover_time.cpp)
  add_executable(fogbot-bench-fleet-scale ${CMAKE_CURRENT_SOURCE_DIR}/fleet_scale.cpp)
  target_link_libraries(fogbot-bench-fleet-scale PRIVATE fogbot::robot_emulator fogbot::root_include)
  # streaming=N plays the build's recorded camera stream (bench/emulator.cmake).
  target_compile_definitions(fogbot-bench-fleet-scale PRIVATE FOGBOT_RECORDING="${FOGBOT_RECORDING}")
  if(TARGET fogbot-recorded-frames)
    add_dependencies(fogbot-bench-fleet-scale fogbot-recorded-frames)
  endif()
  if(TARGET fogbot-detector)  # detectors=K
    add_dependencies(fogbot-bench-fleet-scale fogbot-detector)
  endif()
  foreach(program fogbot-bench-fleet-latency fogbot-bench-failover fogbot-bench-fleet-scale)
    target_link_libraries(${program} PRIVATE fogbot::nats_cluster fogbot::transport fogbot::stats_json fogbot::json
                          fogbot::warnings)
    target_compile_definitions(${program} PRIVATE FOGBOT_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
    add_dependencies(${program} fogbot-server fogbot-edge)
  endforeach()
endif()

# Detection workers (docs/fleet.md, "Detection workers"): streaming robots served per node, local
# detection only and with two fogbot-detector processes. The robots are the emulated ones
# (bench/emulated_fleet.hpp) playing the build's recorded camera stream (bench/emulator.cmake).
if(TARGET fogbot::scenario AND TARGET fogbot-server AND TARGET fogbot-detector AND TARGET fogbot-recorded-frames)
  add_executable(fogbot-bench-detect-offload ${CMAKE_CURRENT_SOURCE_DIR}/detect_offload.cpp)
  target_link_libraries(fogbot-bench-detect-offload PRIVATE fogbot::nats_cluster fogbot::transport fogbot::stats_json
                        fogbot::json fogbot::robot_emulator fogbot::detect_service fogbot::warnings fogbot::root_include)
  target_compile_definitions(fogbot-bench-detect-offload PRIVATE FOGBOT_BIN_DIR="${PROJECT_BINARY_DIR}/bin"
                             FOGBOT_RECORDING="${FOGBOT_RECORDING}")
  add_dependencies(fogbot-bench-detect-offload fogbot-server fogbot-detector fogbot-recorded-frames)
endif()
