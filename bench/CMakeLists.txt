# Google Benchmark programs: bench/*.cpp -> build/sheer_benchmarks.
find_package(benchmark REQUIRED)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(sources)
  add_executable(sheer_benchmarks ${sources})
  target_link_libraries(sheer_benchmarks PRIVATE sheer_render sheer_cloth benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(sheer_benchmarks PRIVATE SHEER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(sheer_benchmarks PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()
