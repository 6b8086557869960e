# fuzz/: libFuzzer target for the .mcs container, its replay driver, and the seed corpus
# generator. The replay driver is always built and runs the committed corpus under ctest;
# the libFuzzer binary needs MC_BUILD_FUZZERS=ON and clang. See fuzz/README.md.

# Replay: the fuzz function linked against the normal mc_format.
add_executable(container_fuzz_replay container_fuzz.cpp container_fuzz_replay.cpp)
target_link_libraries(container_fuzz_replay PRIVATE mc_format mc_warnings)
add_test(NAME container_fuzz_replay
         COMMAND container_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/container)

# The decoder target (container + Draco keyframes), replayed over the container corpus, the
# golden streams and its own seeds.
add_executable(decoder_fuzz_replay decoder_fuzz.cpp container_fuzz_replay.cpp)
target_link_libraries(decoder_fuzz_replay PRIVATE mc_codec mc_format mc_warnings)
add_test(NAME decoder_fuzz_replay
         COMMAND decoder_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/container
                 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/decoder ${PROJECT_SOURCE_DIR}/corpus/golden/v1.0
                 ${PROJECT_SOURCE_DIR}/corpus/golden/v1.1 ${PROJECT_SOURCE_DIR}/corpus/golden/v1.2
                 ${PROJECT_SOURCE_DIR}/corpus/golden/v1.3 ${PROJECT_SOURCE_DIR}/corpus/golden/v1.4
                 ${PROJECT_SOURCE_DIR}/corpus/golden/v1.5 ${PROJECT_SOURCE_DIR}/corpus/golden/v1.6
                 ${PROJECT_SOURCE_DIR}/corpus/golden/v1.7 ${PROJECT_SOURCE_DIR}/corpus/golden/v1.8)

# Seed corpus generator (run by hand: make_container_corpus fuzz/corpus/container).
add_executable(make_container_corpus EXCLUDE_FROM_ALL make_container_corpus.cpp)
target_link_libraries(make_container_corpus PRIVATE mc_format mc_warnings)

if(MC_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MC_BUILD_FUZZERS needs clang (CC=clang CXX=clang++)")
  endif()
  # The fuzzer instruments format/ itself, so it compiles mc_format's sources again with
  # coverage and sanitizers rather than linking the uninstrumented library.
  get_target_property(mc_format_sources mc_format SOURCES)
  get_target_property(mc_format_dir mc_format SOURCE_DIR)
  list(TRANSFORM mc_format_sources PREPEND "${mc_format_dir}/")
  set(mc_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer -g)
  add_executable(container_fuzz container_fuzz.cpp ${mc_format_sources})
  target_include_directories(container_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(container_fuzz PRIVATE mc_base mc_warnings zstd::libzstd_shared)
  target_compile_options(container_fuzz PRIVATE ${mc_fuzz_flags})
  target_link_options(container_fuzz PRIVATE ${mc_fuzz_flags})

  # The decoding path: format/ again plus the codec's decoder sources, instrumented; Draco
  # itself is the system library (not instrumented, but its crashes and over-reads into our
  # buffers still show).
  set(mc_decoder_sources ${PROJECT_SOURCE_DIR}/codec/mesh.cpp
      ${PROJECT_SOURCE_DIR}/codec/keyframe_codec.cpp ${PROJECT_SOURCE_DIR}/codec/predicted_frame.cpp
      ${PROJECT_SOURCE_DIR}/codec/residual_coder.cpp ${PROJECT_SOURCE_DIR}/codec/label_coder.cpp
      ${PROJECT_SOURCE_DIR}/codec/region_flood.cpp ${PROJECT_SOURCE_DIR}/codec/reuse_split.cpp
      ${PROJECT_SOURCE_DIR}/codec/seam_fill.cpp ${PROJECT_SOURCE_DIR}/codec/seam_strip.cpp
      ${PROJECT_SOURCE_DIR}/codec/decoder.cpp)
  add_executable(decoder_fuzz decoder_fuzz.cpp ${mc_format_sources} ${mc_decoder_sources})
  target_include_directories(decoder_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(decoder_fuzz PRIVATE mc_base mc_warnings zstd::libzstd_shared
    draco::draco)
  target_compile_options(decoder_fuzz PRIVATE ${mc_fuzz_flags})
  target_link_options(decoder_fuzz PRIVATE ${mc_fuzz_flags})
endif()
