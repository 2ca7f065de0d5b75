# bench_synth_stages as WebAssembly, run by Node with direct file access
# (tools/bench/bench_synth.mjs). A project of its own over the library, so the
# package build stays as it is:
#   NODE_PATH=/usr/share/nodejs emcmake cmake -S tools/bench/wasm -B build/bench-wasm \
#     -DCMAKE_BUILD_TYPE=Release -DCMAKE_CROSSCOMPILING_EMULATOR=/usr/bin/node
#   cmake --build build/bench-wasm -j2 --target bench_synth_stages
cmake_minimum_required(VERSION 3.20)
project(mouthpiece_bench_wasm LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# The library's targets (mp_core), none of them built unless needed; its web
# module goes to this build's own directory rather than web/dist.
set(MOUTHPIECE_WEB_DIST "${CMAKE_BINARY_DIR}/web-dist" CACHE PATH "unused here")
add_subdirectory(../../.. mouthpiece EXCLUDE_FROM_ALL)

add_executable(bench_synth_stages ../bench_synth_stages.cpp)
target_link_libraries(bench_synth_stages PRIVATE mp_core)
# The library sets SIMD and wasm exceptions for the targets under its own
# directory; code linked with it must use the same exception scheme.
target_compile_options(bench_synth_stages PRIVATE -msimd128 -fwasm-exceptions)
target_link_options(bench_synth_stages PRIVATE -fwasm-exceptions -O3 -sNODERAWFS=1 -sALLOW_MEMORY_GROWTH=1 -sENVIRONMENT=node)
# .cjs: the glue is CommonJS, and the repository's package.json says "type": "module".
set_target_properties(bench_synth_stages PROPERTIES SUFFIX .cjs)

# bench_nn the same way: the encoder forward's cost per frame in WebAssembly.
add_executable(bench_nn ../bench_nn.cpp)
target_link_libraries(bench_nn PRIVATE mp_core)
target_compile_options(bench_nn PRIVATE -msimd128 -fwasm-exceptions)
target_link_options(bench_nn PRIVATE -fwasm-exceptions -O3 -sALLOW_MEMORY_GROWTH=1 -sENVIRONMENT=node)
set_target_properties(bench_nn PROPERTIES SUFFIX .cjs)
