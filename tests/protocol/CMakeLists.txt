fogbot_add_test(protocol_test
  SOURCES codec_test.cpp replay_window_test.cpp clock_sync_test.cpp frame_assembly_test.cpp keys_test.cpp
          session_keeper_test.cpp cluster_envelope_test.cpp frame_fec_test.cpp fec_policy_test.cpp fragment_loss_test.cpp
          golden_test.cpp stream_rate_test.cpp video_pacer_test.cpp
  LIBS fogbot::protocol fogbot::sodium)
target_compile_definitions(protocol_test PRIVATE FOGBOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Bounded libFuzzer runs of the datagram decoder and of the serial link's frame decoder, 60 s each (clang
# is on the machine; skipped without it).
find_program(FOGBOT_CLANGXX clang++)
if(FOGBOT_CLANGXX)
  add_test(NAME protocol_decode_fuzz
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_run.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR} 60)
  set_tests_properties(protocol_decode_fuzz PROPERTIES LABELS fuzz TIMEOUT 600)
  add_test(NAME firmware_link_decode_fuzz
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_run.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/link 60
                   fogbot-fuzz-link-decode protocol,firmware firmware/fuzz/corpus)
  set_tests_properties(firmware_link_decode_fuzz PROPERTIES LABELS fuzz TIMEOUT 600)
endif()
