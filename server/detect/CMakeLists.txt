# Detection workers of a fleet (docs/fleet.md, "Detection workers").
#
# fogbot::detect_core: the jobs and replies between nodes and workers (signed codec) and the offload
# policy (OffloadGate, OffloadSchedule). Pure: no NATS, no sockets, no clock.
add_library(fogbot_detect_core detect_job.cpp offload_policy.cpp)
add_library(fogbot::detect_core ALIAS fogbot_detect_core)
target_link_libraries(fogbot_detect_core PUBLIC fogbot::server_core fogbot::protocol PRIVATE fogbot::sodium fogbot::warnings)

# fogbot::detect_service: a job run through the server's vision pipeline.
add_library(fogbot_detect_service detect_service.cpp)
add_library(fogbot::detect_service ALIAS fogbot_detect_service)
target_link_libraries(fogbot_detect_service PUBLIC fogbot::detect_core fogbot::vision PRIVATE fogbot::warnings)

# fogbot-detector: the worker program (cnats queue subscription).
add_library(fogbot_detector_node detector_node.cpp)
add_library(fogbot::detector_node ALIAS fogbot_detector_node)
target_link_libraries(fogbot_detector_node PUBLIC fogbot::detect_service fogbot::json PRIVATE fogbot::nats fogbot::warnings)
add_executable(fogbot-detector detector_main.cpp)
target_link_libraries(fogbot-detector PRIVATE fogbot::detector_node fogbot::cluster_core fogbot::cli fogbot::warnings)
