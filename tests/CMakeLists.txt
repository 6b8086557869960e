# Tests mirror the sources: tests/<folder>/<unit>_test.cpp. Real sequences are read from
# ../shared/corpus (MC_SHARED_DIR); tests that need them skip with a message when absent.
include(GoogleTest)
get_filename_component(MC_SHARED_DIR_DEFAULT "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
set(MC_SHARED_DIR "${MC_SHARED_DIR_DEFAULT}" CACHE PATH "The shared folder beside the repo")

# mc_add_test(NAME <name> SOURCES <files...> LIBS <targets...>)
function(mc_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} mc_warnings GTest::gtest GTest::gtest_main)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${T_NAME} PRIVATE
    MC_SHARED_DIR="${MC_SHARED_DIR}" MC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

add_subdirectory(base)
add_subdirectory(format)
add_subdirectory(codec)
if(MC_BUILD_MATCHER)
  add_subdirectory(matcher)
endif()
if(MC_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
add_subdirectory(corpus)
