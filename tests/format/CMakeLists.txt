# Tests of format/ (see ../CMakeLists.txt for mc_add_test).
mc_add_test(NAME crc32c_test SOURCES crc32c_test.cpp LIBS mc_format)
mc_add_test(NAME file_io_test SOURCES file_io_test.cpp LIBS mc_format)
