# libFuzzer targets for the scene loaders (option SHEER_FUZZ, clang only). Every Sheer target is
# instrumented; run e.g. `build-fuzz/tests/fuzz/obj_fuzz tests/fuzz/corpus/obj -max_total_time=300`.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SHEER_FUZZ needs clang for libFuzzer (configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()
target_compile_options(sheer_options INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer>)
target_link_options(sheer_options INTERFACE -fsanitize=address,undefined)

foreach(name obj scene)
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE sheer_scene)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
