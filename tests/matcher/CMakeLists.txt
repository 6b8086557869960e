# Tests of matcher/ (see ../CMakeLists.txt for mc_add_test).
mc_add_test(NAME surface_test SOURCES surface_test.cpp LIBS mc_matcher)
mc_add_test(NAME manifold_test SOURCES manifold_test.cpp LIBS mc_matcher)
mc_add_test(NAME preprocess_test SOURCES preprocess_test.cpp LIBS mc_matcher)
mc_add_test(NAME parameterize_test SOURCES parameterize_test.cpp LIBS mc_matcher)
mc_add_test(NAME laplacian_align_test SOURCES laplacian_align_test.cpp LIBS mc_matcher)
mc_add_test(NAME patch_map_test SOURCES patch_map_test.cpp LIBS mc_matcher)
mc_add_test(NAME patch_error_test SOURCES patch_error_test.cpp LIBS mc_matcher)
mc_add_test(NAME pair_validate_test SOURCES pair_validate_test.cpp LIBS mc_matcher)
