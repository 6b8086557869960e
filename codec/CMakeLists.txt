# codec/: mesh type, mesh I/O, preprocessing-free frame coding (Draco keyframes), encoder and
# decoder. Links format/, Draco and tinygltf; never CGAL (the decoder must build without it).
add_library(mc_codec
  mesh.cpp
  # mesh-io: begin (frame readers and writers)
  mesh_io.cpp
  obj_io.cpp
  ply_io.cpp
  stl_io.cpp
  gltf_io.cpp
  glb_writer.cpp
  frame_source.cpp
  # mesh-io: end
  # keyframe-codec: begin
  keyframe_codec.cpp
  predicted_frame.cpp
  label_coder.cpp
  region_flood.cpp
  residual_coder.cpp
  reuse_split.cpp
  seam_fill.cpp
  seam_strip.cpp
  encoder.cpp
  decoder.cpp
  # keyframe-codec: end
)
target_link_libraries(mc_codec PUBLIC mc_base mc_format PRIVATE mc_warnings draco::draco
  TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
target_include_directories(mc_codec PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(mc_codec PRIVATE MC_VERSION="${PROJECT_VERSION}")
# Predicted frames are rebuilt with floating point that must give the same bits in the encoder
# and the decoder (codec/predicted_frame.h): no fused multiply-add contraction.
target_compile_options(mc_codec PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)

# predictor: begin (the encoder side of predicted frames; needs the matcher, so the decoder
# library above does not link it)
if(MC_BUILD_MATCHER)
  add_library(mc_predict frame_predictor.cpp fit_hits.cpp same_connectivity.cpp seam_zipper.cpp)
  target_link_libraries(mc_predict PUBLIC mc_codec mc_matcher PRIVATE mc_warnings
    nanoflann::nanoflann nlohmann_json::nlohmann_json)
  target_include_directories(mc_predict PUBLIC ${PROJECT_SOURCE_DIR})
endif()
# predictor: end
