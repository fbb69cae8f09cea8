# One test program per stage: tests/<stage>/*.cpp -> test_<stage>, linked with sheer_<stage>.
find_package(GTest REQUIRED)
include(GoogleTest)

function(sheer_stage_tests stage)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${stage} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cpp)
  if(TARGET sheer_${stage})
    target_link_libraries(test_${stage} PRIVATE sheer_${stage})
  endif()
  target_link_libraries(test_${stage} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_include_directories(test_${stage} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${stage} PRIVATE SHEER_MODELS_DIR="${SHEER_MODELS_DIR}"
                             SHEER_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SHEER_BINARY="$<TARGET_FILE:sheer>")
  add_dependencies(test_${stage} sheer)
  gtest_discover_tests(test_${stage} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${stage})
endfunction()

sheer_stage_tests(base)
sheer_stage_tests(bsdf)
sheer_stage_tests(scene)
sheer_stage_tests(kdtree)
sheer_stage_tests(cloth)
sheer_stage_tests(render)
if(SHEER_VIEWER)
  sheer_stage_tests(viewer)
endif()
# Degenerate geometry at scale and other robustness checks that need several stages.
sheer_stage_tests(robustness sheer_render sheer_kdtree sheer_cloth sheer_scene)
# Tests of the command-line program as a user runs it (build/sheer).
sheer_stage_tests(app sheer_render)

# libFuzzer targets of the scene loaders (clang only).
option(SHEER_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
if(SHEER_FUZZ)
  add_subdirectory(fuzz)
endif()
