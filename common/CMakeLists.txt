# fogbot::stats: percentile summaries of a sample (pure, no dependencies), and fogbot::stats_json,
# their JSON form for reports. Built in every configuration, whatever FOGBOT_AREAS says, because
# any area may link it.
add_library(fogbot_stats percentiles.cpp)
add_library(fogbot::stats ALIAS fogbot_stats)
target_link_libraries(fogbot_stats PUBLIC fogbot::root_include PRIVATE fogbot::warnings)

add_library(fogbot_stats_json percentiles_json.cpp)
add_library(fogbot::stats_json ALIAS fogbot_stats_json)
target_link_libraries(fogbot_stats_json PUBLIC fogbot_stats fogbot::json PRIVATE fogbot::warnings)

# fogbot::json_lines: a file of JSON lines (the programs' --trace output).
add_library(fogbot_json_lines json_lines.cpp)
add_library(fogbot::json_lines ALIAS fogbot_json_lines)
target_link_libraries(fogbot_json_lines PUBLIC fogbot::root_include fogbot::json PRIVATE fogbot::warnings)

# fogbot::cli: every program's command line (CLI11, header-only in Debian's libcli11-dev).
add_library(fogbot_cli cli.cpp cli_checks.cpp)
add_library(fogbot::cli ALIAS fogbot_cli)
target_link_libraries(fogbot_cli PUBLIC fogbot::root_include fogbot::cli11 PRIVATE fogbot::warnings)

# fogbot::tick_schedule: the fixed-rate schedule every loop runs on (pure; transport::FixedTick runs it).
add_library(fogbot_tick_schedule tick_schedule.cpp)
add_library(fogbot::tick_schedule ALIAS fogbot_tick_schedule)
target_link_libraries(fogbot_tick_schedule PUBLIC fogbot::root_include PRIVATE fogbot::warnings)

# fogbot::camera_model: the one definition of a camera's intrinsics, distortion and pickup geometry
# (pure), shared by the renderer, the protocol, the edge and the server; fogbot::camera_model_file,
# its calibration file (JSON).
add_library(fogbot_camera_model camera_model.cpp)
add_library(fogbot::camera_model ALIAS fogbot_camera_model)
target_link_libraries(fogbot_camera_model PUBLIC fogbot::root_include PRIVATE fogbot::warnings)

add_library(fogbot_camera_model_file camera_model_file.cpp)
add_library(fogbot::camera_model_file ALIAS fogbot_camera_model_file)
target_link_libraries(fogbot_camera_model_file PUBLIC fogbot_camera_model PRIVATE fogbot::json fogbot::warnings)

# fogbot::relay_rotation: which relay node of a list a client talks to, and when it moves on (pure).
add_library(fogbot_relay_rotation relay_rotation.cpp)
add_library(fogbot::relay_rotation ALIAS fogbot_relay_rotation)
target_link_libraries(fogbot_relay_rotation PUBLIC fogbot::root_include PRIVATE fogbot::warnings)
