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
