# tools/: command-line front ends. They turn flags into library calls and exit codes.
add_library(mc_tool_common STATIC tool_common.cpp)
target_link_libraries(mc_tool_common PUBLIC mc_base CLI11::CLI11 PRIVATE mc_format mc_warnings)
target_include_directories(mc_tool_common PUBLIC ${PROJECT_SOURCE_DIR})

# codec tools: begin
# The decoding tools build without the matcher (and so without CGAL); the encoder needs it.
if(MC_BUILD_MATCHER)
  add_executable(mcenc mcenc.cpp)
  target_link_libraries(mcenc PRIVATE mc_codec mc_predict mc_matcher mc_tool_common mc_warnings
    nlohmann_json::nlohmann_json)
endif()
add_executable(mcdec mcdec.cpp)
target_link_libraries(mcdec PRIVATE mc_codec mc_tool_common mc_warnings)
add_executable(mcinfo mcinfo.cpp)
target_link_libraries(mcinfo PRIVATE mc_codec mc_tool_common mc_warnings
  nlohmann_json::nlohmann_json)
# codec tools: end

# mcmatch: the matcher's stages as subcommands (mcmatch.cpp dispatches; one file each).
if(MC_BUILD_MATCHER)
  add_executable(mcmatch mcmatch.cpp mcmatch_common.cpp mcmatch_seeds.cpp mcmatch_pair.cpp
    mcmatch_match.cpp mcmatch_sequence.cpp)
  target_link_libraries(mcmatch PRIVATE mc_codec mc_format mc_matcher mc_tool_common mc_warnings
    CLI11::CLI11 nlohmann_json::nlohmann_json)
endif()

# mccorpus: begin (the generator library in ../corpus, and the tool that drives it)
add_subdirectory(${PROJECT_SOURCE_DIR}/corpus ${PROJECT_BINARY_DIR}/corpus)
add_executable(mccorpus mccorpus.cpp)
target_link_libraries(mccorpus PRIVATE mc_corpus mc_warnings CLI11::CLI11 TBB::tbb)
# mccorpus: end
