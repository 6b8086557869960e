# base/: the Status type and the parallel loop shared by every layer (header only, standard
# library only).
add_library(mc_base INTERFACE)
target_include_directories(mc_base INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(mc_base INTERFACE mc_warnings Threads::Threads)
