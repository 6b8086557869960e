# Tests of corpus/, tools/mccorpus and bench/equal_error.h (see ../CMakeLists.txt for mc_add_test). mc_corpus is
# defined by tools/CMakeLists.txt, so these tests exist when the tools are built.
if(TARGET mc_corpus AND TARGET mc_matcher)
  mc_add_test(NAME corpus_generator_test SOURCES generator_test.cpp
    LIBS mc_corpus mc_matcher TBB::tbb)
  mc_add_test(NAME rigid_seeds_test SOURCES rigid_seeds_test.cpp LIBS mc_corpus mc_matcher)
  mc_add_test(NAME mccorpus_cli_test SOURCES mccorpus_cli_test.cpp LIBS mc_base)
  target_compile_definitions(mccorpus_cli_test PRIVATE MCCORPUS_PATH="$<TARGET_FILE:mccorpus>")
  add_dependencies(mccorpus_cli_test mccorpus)
endif()
# bench/equal_error.h (header only), the equal-error reading of mcbench.
mc_add_test(NAME equal_error_test SOURCES equal_error_test.cpp LIBS mc_base)
