# Tests mirror the source tree; each area's tests live in their own folder with their own CMakeLists.
# fogbot_add_test(NAME sources... LIBS libs...) builds one GoogleTest binary and registers its tests.
function(fogbot_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock
                        fogbot::warnings fogbot::root_include)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

foreach(area common firmware protocol edge_agent/core sim/camera sim sim/network sim/emulator server/vision server/ibvs console/core
             protocol/transport edge_agent edge_agent/calibrate server console system soak bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt AND (FOGBOT_AREAS STREQUAL "all" OR area IN_LIST FOGBOT_AREAS))
    add_subdirectory(${area})
  endif()
endforeach()
