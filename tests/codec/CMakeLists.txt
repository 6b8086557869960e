# Tests of codec/ (see ../CMakeLists.txt for mc_add_test).
mc_add_test(NAME mesh_test SOURCES mesh_test.cpp LIBS mc_codec)
mc_add_test(NAME keyframe_codec_test SOURCES keyframe_codec_test.cpp LIBS mc_codec)
mc_add_test(NAME encoder_test SOURCES encoder_test.cpp LIBS mc_codec)
mc_add_test(NAME golden_test SOURCES golden_test.cpp LIBS mc_codec)
mc_add_test(NAME predicted_frame_test SOURCES predicted_frame_test.cpp LIBS mc_codec)
mc_add_test(NAME residual_coder_test SOURCES residual_coder_test.cpp LIBS mc_codec)
mc_add_test(NAME label_coder_test SOURCES label_coder_test.cpp LIBS mc_codec)
mc_add_test(NAME region_flood_test SOURCES region_flood_test.cpp LIBS mc_codec)
mc_add_test(NAME seam_fill_test SOURCES seam_fill_test.cpp LIBS mc_codec)
mc_add_test(NAME seam_strip_test SOURCES seam_strip_test.cpp LIBS mc_codec)
mc_add_test(NAME reuse_split_test SOURCES reuse_split_test.cpp LIBS mc_codec)
if(MC_BUILD_MATCHER)
  mc_add_test(NAME predictor_test SOURCES predictor_test.cpp
    LIBS mc_predict mc_codec mc_matcher mc_corpus)
  mc_add_test(NAME same_connectivity_test SOURCES same_connectivity_test.cpp
    LIBS mc_predict mc_codec mc_format)
  mc_add_test(NAME seam_zipper_test SOURCES seam_zipper_test.cpp
    LIBS mc_predict mc_codec mc_matcher)
  mc_add_test(NAME fit_hits_test SOURCES fit_hits_test.cpp LIBS mc_predict mc_matcher)
endif()
# mesh-io: begin
mc_add_test(NAME obj_io_test SOURCES obj_io_test.cpp LIBS mc_codec mc_format)
mc_add_test(NAME ply_io_test SOURCES ply_io_test.cpp LIBS mc_codec mc_format)
mc_add_test(NAME stl_io_test SOURCES stl_io_test.cpp LIBS mc_codec)
mc_add_test(NAME gltf_io_test SOURCES gltf_io_test.cpp
  LIBS mc_codec mc_format draco::draco nlohmann_json::nlohmann_json)
mc_add_test(NAME frame_source_test SOURCES frame_source_test.cpp LIBS mc_codec)
mc_add_test(NAME mesh_io_test SOURCES mesh_io_test.cpp LIBS mc_codec mc_format)
# mesh-io: end
mc_add_test(NAME corpus_roundtrip_test SOURCES corpus_roundtrip_test.cpp LIBS mc_codec)
