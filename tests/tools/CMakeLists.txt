# Tests of tools/ (see ../CMakeLists.txt for mc_add_test).
