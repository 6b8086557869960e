# Tests of corpus/ (see ../CMakeLists.txt for mc_add_test). mc_corpus is defined by
# tools/CMakeLists.txt, so these tests exist when the tools are built.
if(TARGET mc_corpus AND TARGET mc_matcher)
  mc_add_test(NAME corpus_generator_test SOURCES generator_test.cpp
    LIBS mc_corpus mc_matcher TBB::tbb)
endif()
