# fogbot::protocol: messages, codec, authentication, replay window, clock sync, frame assembly and its
# forward error correction (ISA-L). Pure.
add_library(fogbot_protocol
  codec.cpp payload_writer.cpp payload_reader.cpp messages.cpp keys.cpp receiver.cpp replay_window.cpp clock_sync.cpp frame_assembly.cpp session_keeper.cpp
  cluster_envelope.cpp frame_fec.cpp fec_fragmenter.cpp fec_policy.cpp fragment_loss.cpp stream_rate.cpp video_pacer.cpp)
add_library(fogbot::protocol ALIAS fogbot_protocol)
target_link_libraries(fogbot_protocol PUBLIC fogbot::root_include fogbot::camera_model PRIVATE fogbot::sodium fogbot::isal fogbot::warnings)

add_executable(fogbot-keygen keygen/main.cpp)
target_link_libraries(fogbot-keygen PRIVATE fogbot::protocol fogbot::cli fogbot::warnings)

if(FOGBOT_FUZZ)
  # Instrument the library too, so the fuzzer sees coverage inside the decoder.
  target_compile_options(fogbot_protocol PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  add_executable(fogbot-fuzz-decode fuzz/decode_fuzz.cpp)
  target_compile_options(fogbot-fuzz-decode PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fogbot-fuzz-decode PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fogbot-fuzz-decode PRIVATE fogbot::protocol fogbot::warnings)
endif()
