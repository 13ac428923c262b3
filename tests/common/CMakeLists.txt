# Tests of the small shared helpers in common/.
fogbot_add_test(stats_test SOURCES percentiles_test.cpp percentiles_json_test.cpp LIBS fogbot::stats_json)
fogbot_add_test(json_lines_test SOURCES json_lines_test.cpp LIBS fogbot::json_lines)
fogbot_add_test(tick_schedule_test SOURCES tick_schedule_test.cpp LIBS fogbot::tick_schedule)
fogbot_add_test(cli_test SOURCES cli_test.cpp cli_checks_test.cpp LIBS fogbot::cli)
fogbot_add_test(camera_model_test SOURCES camera_model_test.cpp LIBS fogbot::camera_model_file)
fogbot_add_test(relay_rotation_test SOURCES relay_rotation_test.cpp LIBS fogbot::relay_rotation)
