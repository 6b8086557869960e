# Benchmarks: speed targets are measured here, never in timed unit tests. Build in Release.
# Each bench keeps its own section.
if(NOT MC_SHARED_DIR)
  get_filename_component(MC_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
endif()

# mesh-io: begin (bench_mesh_io: OBJ/PLY/GLB read and write throughput)
add_executable(bench_mesh_io bench_mesh_io.cpp)
target_link_libraries(bench_mesh_io PRIVATE mc_codec mc_format mc_warnings draco::draco)
target_compile_definitions(bench_mesh_io PRIVATE MC_SHARED_DIR="${MC_SHARED_DIR}")
# mesh-io: end

# residuals: begin (bench_residuals: predicted-frame residual codings, zstd 1.1 vs range 1.2)
add_executable(bench_residuals bench_residuals.cpp)
target_link_libraries(bench_residuals PRIVATE mc_codec mc_format mc_warnings)
# residuals: end

# preprocess: begin (bench_preprocess: preprocess, patch extraction and ICP speed)
if(MC_BUILD_MATCHER)
  add_executable(bench_preprocess bench_preprocess.cpp)
  target_link_libraries(bench_preprocess PRIVATE mc_matcher mc_codec mc_warnings)
  target_compile_definitions(bench_preprocess PRIVATE MC_SHARED_DIR="${MC_SHARED_DIR}")
endif()
# preprocess: end

# mcbench: begin (the codec against per-frame Draco on sequences: sizes, errors, times)
if(MC_BUILD_MATCHER)
  add_executable(mcbench mcbench.cpp)
  target_link_libraries(mcbench PRIVATE mc_predict mc_codec mc_matcher mc_format mc_warnings CLI11::CLI11
    nlohmann_json::nlohmann_json)
endif()
# mcbench: end

# retessellation: begin (bench_retessellation: a corpus frame against another sampling of its
# own surface, and the predictor on the pair with the perfect motion)
if(MC_BUILD_MATCHER AND TARGET mc_corpus)
  add_executable(bench_retessellation bench_retessellation.cpp)
  target_link_libraries(bench_retessellation PRIVATE mc_predict mc_corpus mc_codec mc_matcher
    mc_warnings)
endif()
# retessellation: end

# patch-pair: begin (bench_patch_pair: one seed pair to a validated patch pair, thesis ch. 4)
if(MC_BUILD_MATCHER)
  add_executable(bench_patch_pair bench_patch_pair.cpp)
  target_link_libraries(bench_patch_pair PRIVATE mc_matcher mc_codec mc_warnings)
  target_compile_definitions(bench_patch_pair PRIVATE MC_SHARED_DIR="${MC_SHARED_DIR}")
endif()
# patch-pair: end

# seeds: begin (bench_seeds: voxelization, Gabor descriptors and seed pairs, thesis ch. 3)
if(MC_BUILD_MATCHER)
  add_executable(bench_seeds bench_seeds.cpp)
  target_link_libraries(bench_seeds PRIVATE mc_matcher mc_codec mc_warnings)
  target_compile_definitions(bench_seeds PRIVATE MC_SHARED_DIR="${MC_SHARED_DIR}")
endif()
# seeds: end

# match: begin (bench_match: global matching of frame pairs, thesis ch. 5-6, Table 6.1 columns)
if(MC_BUILD_MATCHER)
  add_executable(bench_match bench_match.cpp)
  target_link_libraries(bench_match PRIVATE mc_matcher mc_codec mc_warnings)
  target_compile_definitions(bench_match PRIVATE MC_SHARED_DIR="${MC_SHARED_DIR}")
endif()
# match: end

# decode: begin (bench_decode: an existing stream's decode time against per-frame Draco)
add_executable(bench_decode bench_decode.cpp)
target_link_libraries(bench_decode PRIVATE mc_codec mc_format mc_warnings)
# decode: end

# closest-point: begin (bench_closest_point: exact closest-point queries, the predictor's inner loop)
if(MC_BUILD_MATCHER)
  add_executable(bench_closest_point bench_closest_point.cpp)
  target_link_libraries(bench_closest_point PRIVATE mc_matcher mc_codec mc_warnings)
endif()
# closest-point: end
