# Fuzzing the container and model loaders (see tools/fuzz/README.md): the
# structured mutator and what a file is put through, a seeded driver (native;
# in the WASM build a Node program, mp_fuzz.cjs), and with MOUTHPIECE_LIBFUZZER
# a coverage-guided libFuzzer target (clang).
add_library(mp_fuzz_lib STATIC mutator.cpp exercise.cpp)
target_link_libraries(mp_fuzz_lib PUBLIC mp_core)
target_include_directories(mp_fuzz_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(mp_fuzz fuzz_driver.cpp)
target_link_libraries(mp_fuzz PRIVATE mp_fuzz_lib)

if(EMSCRIPTEN)
  # Node with direct file access; the same exception scheme as the library.
  # Synchronous instantiation from the file: Node 20 has a fetch() that
  # Emscripten 3.1.6 would use, and it cannot fetch a path.
  target_compile_options(mp_fuzz_lib PRIVATE -msimd128 -fwasm-exceptions)
  target_compile_options(mp_fuzz PRIVATE -msimd128 -fwasm-exceptions)
  target_link_options(mp_fuzz PRIVATE -fwasm-exceptions -O3 -sNODERAWFS=1 -sALLOW_MEMORY_GROWTH=1
                      -sMAXIMUM_MEMORY=4GB -sENVIRONMENT=node
                      -sWASM_ASYNC_COMPILATION=0)
  set_target_properties(mp_fuzz PROPERTIES SUFFIX .cjs)
else()
  target_compile_options(mp_fuzz_lib PRIVATE -Wall -Wextra)
  target_compile_options(mp_fuzz PRIVATE -Wall -Wextra)
endif()

if(MOUTHPIECE_LIBFUZZER)
  add_executable(mp_fuzz_libfuzzer fuzz_libfuzzer.cpp)
  target_link_libraries(mp_fuzz_libfuzzer PRIVATE mp_fuzz_lib)
  target_link_options(mp_fuzz_libfuzzer PRIVATE -fsanitize=fuzzer)
endif()
