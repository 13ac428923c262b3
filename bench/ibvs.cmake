# fogbot-bench-ibvs: the IBVS pickup controller in the kinematic closed loop of
# tests/server/ibvs/kinematic_loop.hpp, over seeded trials and delays; JSON on stdout.
add_executable(fogbot-bench-ibvs ${CMAKE_CURRENT_LIST_DIR}/ibvs_closed_loop.cpp)
target_link_libraries(fogbot-bench-ibvs PRIVATE fogbot::ibvs fogbot::stats fogbot::json fogbot::warnings
                      fogbot::root_include)
