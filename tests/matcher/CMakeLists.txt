# Tests of matcher/ (see ../CMakeLists.txt for mc_add_test).
mc_add_test(NAME surface_test SOURCES surface_test.cpp LIBS mc_matcher)
mc_add_test(NAME surface_distance_test SOURCES surface_distance_test.cpp LIBS mc_matcher)
mc_add_test(NAME closest_point_test SOURCES closest_point_test.cpp LIBS mc_matcher)
mc_add_test(NAME manifold_test SOURCES manifold_test.cpp LIBS mc_matcher)
mc_add_test(NAME preprocess_test SOURCES preprocess_test.cpp LIBS mc_matcher)
mc_add_test(NAME patch_extract_test SOURCES patch_extract_test.cpp LIBS mc_matcher)
mc_add_test(NAME icp_test SOURCES icp_test.cpp LIBS mc_matcher)
mc_add_test(NAME nonrigid_fit_test SOURCES nonrigid_fit_test.cpp LIBS mc_matcher)
# matcher-I: begin
mc_add_test(NAME voxelize_test SOURCES voxelize_test.cpp LIBS mc_matcher)
mc_add_test(NAME gabor_descriptors_test SOURCES gabor_descriptors_test.cpp LIBS mc_matcher)
mc_add_test(NAME curvature_test SOURCES curvature_test.cpp LIBS mc_matcher)
mc_add_test(NAME seed_points_test SOURCES seed_points_test.cpp LIBS mc_matcher)
# matcher-I: end
mc_add_test(NAME parameterize_test SOURCES parameterize_test.cpp LIBS mc_matcher)
mc_add_test(NAME laplacian_align_test SOURCES laplacian_align_test.cpp LIBS mc_matcher)
mc_add_test(NAME patch_map_test SOURCES patch_map_test.cpp LIBS mc_matcher)
mc_add_test(NAME patch_error_test SOURCES patch_error_test.cpp LIBS mc_matcher)
mc_add_test(NAME pair_validate_test SOURCES pair_validate_test.cpp LIBS mc_matcher)
mc_add_test(NAME patch_pair_test SOURCES patch_pair_test.cpp LIBS mc_matcher)
# matcher-III: begin
mc_add_test(NAME global_match_test SOURCES global_match_test.cpp LIBS mc_matcher)
mc_add_test(NAME patch_sync_test SOURCES patch_sync_test.cpp LIBS mc_matcher)
# matcher-III: end
