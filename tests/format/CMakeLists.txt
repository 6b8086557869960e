# Tests of format/ (see ../CMakeLists.txt for mc_add_test).
mc_add_test(NAME crc32c_test SOURCES crc32c_test.cpp LIBS mc_format)
mc_add_test(NAME file_io_test SOURCES file_io_test.cpp LIBS mc_format)
# container: begin
mc_add_test(NAME bytes_test SOURCES bytes_test.cpp LIBS mc_format)
mc_add_test(NAME byte_io_test SOURCES byte_io_test.cpp LIBS mc_format)
mc_add_test(NAME compression_test SOURCES compression_test.cpp LIBS mc_format)
mc_add_test(NAME range_coder_test SOURCES range_coder_test.cpp LIBS mc_format)
mc_add_test(NAME container_test SOURCES container_test.cpp LIBS mc_format)
# container: end
