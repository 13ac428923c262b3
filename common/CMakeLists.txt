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
