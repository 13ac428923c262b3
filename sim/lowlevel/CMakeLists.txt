# The whole-system scenes, and the simulated robot served as an external low-level controller
# (`fogbot-sim --serve`, docs/balancer_link.md). These sit on top of fogbot::sim and the protocol.
add_library(fogbot_sim_scenes scenes.cpp)
add_library(fogbot::sim_scenes ALIAS fogbot_sim_scenes)
target_link_libraries(fogbot_sim_scenes PUBLIC fogbot::sim PRIVATE fogbot::warnings)

add_library(fogbot_sim_serve serve.cpp)
add_library(fogbot::sim_serve ALIAS fogbot_sim_serve)
target_link_libraries(fogbot_sim_serve PUBLIC fogbot::sim_scenes fogbot::transport fogbot::json
                      PRIVATE fogbot::opencv fogbot::warnings)

# fogbot-sim (sim/CMakeLists.txt) gains its --serve mode here, where the protocol is available.
target_link_libraries(fogbot-sim PRIVATE fogbot::sim_serve)
