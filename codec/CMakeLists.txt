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
  encoder.cpp
  decoder.cpp
  # keyframe-codec: end
)
target_link_libraries(mc_codec PUBLIC mc_base mc_format PRIVATE mc_warnings draco::draco
  TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
target_include_directories(mc_codec PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(mc_codec PRIVATE MC_VERSION="${PROJECT_VERSION}")
