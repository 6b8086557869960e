# Tests of base/ (see ../CMakeLists.txt for mc_add_test).
mc_add_test(NAME parallel_test SOURCES parallel_test.cpp LIBS mc_base)
