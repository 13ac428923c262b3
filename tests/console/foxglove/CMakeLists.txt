fogbot_add_test(fogbot_foxglove_tests
  SOURCES
    client_queue_test.cpp
    foxglove_hub_test.cpp
    ws_protocol_test.cpp
  LIBS fogbot::foxglove_core)

# The live view against the real fogbot-console and the fake server, with Foxglove's own client
# library (@foxglove/ws-protocol), its schemas (@foxglove/schemas) and its MCAP reader (@mcap/core),
# installed into the build directory (never globally) by a CTest fixture.
find_program(FOGBOT_NODE node)
find_program(FOGBOT_NPM npm)
if(FOGBOT_NODE AND FOGBOT_NPM)
  set(FOGBOT_FOXGLOVE_CLIENT_DIR ${PROJECT_BINARY_DIR}/foxglove-client)
  add_test(NAME console.foxglove_client_install
           COMMAND ${FOGBOT_NPM} install --prefix ${FOGBOT_FOXGLOVE_CLIENT_DIR} --no-audit --no-fund
                   --loglevel=error @foxglove/ws-protocol@0.8 @foxglove/schemas@2 @mcap/core)
  set_tests_properties(console.foxglove_client_install PROPERTIES FIXTURES_SETUP console_foxglove_client
                       TIMEOUT 300 LABELS unit)
  foreach(test live_view teleop_observe stalled_client)
    add_test(NAME console.foxglove_${test}
             COMMAND ${FOGBOT_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/${test}_test.cjs ${PROJECT_BINARY_DIR}/bin
                     ${PROJECT_BINARY_DIR}/tests ${CMAKE_CURRENT_BINARY_DIR}/${test})
    set_tests_properties(console.foxglove_${test} PROPERTIES
                         FIXTURES_REQUIRED console_foxglove_client
                         ENVIRONMENT "NODE_PATH=${FOGBOT_FOXGLOVE_CLIENT_DIR}/node_modules"
                         TIMEOUT 120 LABELS system)
  endforeach()
endif()
