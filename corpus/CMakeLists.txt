# corpus/: the synthetic sequence generator (library mc_corpus, used by tools/mccorpus and the
# tests). Iso-surfaces come from OpenVDB (libopenvdb-dev). Debian's FindOpenVDB module wants
# Boost components that the headers we use do not need, so the library is found directly;
# its half type comes from Imath and its threads from TBB.
# (Imath's CMake config is skipped too: Debian's lists PyImath files it does not install.)
find_path(MC_OPENVDB_INCLUDE_DIR openvdb/openvdb.h)
find_library(MC_OPENVDB_LIBRARY openvdb)
find_library(MC_IMATH_LIBRARY NAMES Imath-3_1 Imath)  # libimath-dev, from libopenvdb-dev
if(NOT MC_OPENVDB_INCLUDE_DIR OR NOT MC_OPENVDB_LIBRARY OR NOT MC_IMATH_LIBRARY)
  message(FATAL_ERROR "OpenVDB not found: run scripts/install-deps.sh (libopenvdb-dev)")
endif()
find_package(TBB CONFIG REQUIRED GLOBAL) # libtbb-dev
if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 CONFIG REQUIRED)  # libeigen3-dev
endif()
add_library(mc_openvdb INTERFACE)
target_include_directories(mc_openvdb SYSTEM INTERFACE ${MC_OPENVDB_INCLUDE_DIR})
target_link_libraries(mc_openvdb INTERFACE ${MC_OPENVDB_LIBRARY} ${MC_IMATH_LIBRARY} TBB::tbb)

add_library(mc_corpus
  fields.cpp
  extract.cpp
  generator.cpp
)
target_link_libraries(mc_corpus PUBLIC mc_base mc_codec Eigen3::Eigen PRIVATE mc_warnings
  mc_format mc_openvdb nlohmann_json::nlohmann_json)
target_include_directories(mc_corpus PUBLIC ${PROJECT_SOURCE_DIR})
