if(TARGET mcenc)
# Tests of tools/: the command-line tools run as a user runs them.
mc_add_test(NAME tools_test SOURCES tools_test.cpp LIBS mc_codec mc_format
  nlohmann_json::nlohmann_json)
target_compile_definitions(tools_test PRIVATE MCENC="$<TARGET_FILE:mcenc>"
  MCDEC="$<TARGET_FILE:mcdec>" MCINFO="$<TARGET_FILE:mcinfo>")
add_dependencies(tools_test mcenc mcdec mcinfo)
endif()
