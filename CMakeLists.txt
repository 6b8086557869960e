# meshcache: a codec for animated meshes whose geometry and topology change every frame.
cmake_minimum_required(VERSION 3.25)
project(meshcache VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MC_WERROR "Treat compiler warnings as errors" OFF)
option(MC_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MC_BUILD_TOOLS "Build mcenc, mcdec, mcinfo, mcmatch, mccorpus, mcbench" ON)
option(MC_BUILD_MATCHER "Build the matcher (needs CGAL, Eigen, nanoflann)" ON)
option(MC_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(MC_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

# Warnings for our own targets only (third-party headers are included as SYSTEM).
add_library(mc_warnings INTERFACE)
target_compile_options(mc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${MC_WERROR}>:-Werror>)
if(MC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies: Debian 12 packages (scripts/install-deps.sh installs them).
find_package(zstd CONFIG REQUIRED)          # libzstd-dev
find_package(draco CONFIG REQUIRED)         # libdraco-dev
find_package(TinyGLTF CONFIG REQUIRED)      # libtinygltf-dev
find_package(nlohmann_json CONFIG REQUIRED) # nlohmann-json3-dev (tinygltf's JSON, metadata)
find_package(Threads REQUIRED)
if(MC_BUILD_MATCHER)
  find_package(Eigen3 CONFIG REQUIRED)      # libeigen3-dev
  find_package(CGAL CONFIG REQUIRED)        # libcgal-dev
  find_package(nanoflann CONFIG REQUIRED)   # libnanoflann-dev
endif()
if(MC_BUILD_TOOLS)
  find_package(CLI11 CONFIG REQUIRED)       # libcli11-dev
endif()

add_subdirectory(base)
add_subdirectory(format)
add_subdirectory(codec)
if(MC_BUILD_MATCHER)
  add_subdirectory(matcher)
endif()
if(MC_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(MC_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)       # libgtest-dev
  add_subdirectory(tests)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt AND MC_BUILD_TOOLS)
  add_subdirectory(bench)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
