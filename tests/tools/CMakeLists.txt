if(TARGET mcenc)
# Tests of tools/: the command-line tools run as a user runs them.
mc_add_test(NAME tools_test SOURCES tools_test.cpp LIBS mc_codec mc_format
  nlohmann_json::nlohmann_json)
target_compile_definitions(tools_test PRIVATE MCENC="$<TARGET_FILE:mcenc>"
  MCDEC="$<TARGET_FILE:mcdec>" MCINFO="$<TARGET_FILE:mcinfo>")
add_dependencies(tools_test mcenc mcdec mcinfo)
endif()
# matcher-III: begin (mcmatch two-mesh and --sequence modes)
if(TARGET mcmatch)
mc_add_test(NAME mcmatch_match_test SOURCES mcmatch_match_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(mcmatch_match_test PRIVATE MCMATCH="$<TARGET_FILE:mcmatch>")
add_dependencies(mcmatch_match_test mcmatch)
endif()
# matcher-III: end
