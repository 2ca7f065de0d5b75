# The fuzz driver as WebAssembly, run by Node with direct file access, so the
# WASM campaign exercises the core as the browser runs it (32-bit sizes):
#   NODE_PATH=/usr/share/nodejs emcmake cmake -S tools/fuzz/wasm -B build/wasm-fuzz \
#     -DCMAKE_BUILD_TYPE=Release -DCMAKE_CROSSCOMPILING_EMULATOR=/usr/bin/node
#   cmake --build build/wasm-fuzz -j2 --target mp_fuzz
#   node build/wasm-fuzz/fuzz/mp_fuzz.cjs models/grid-s1.mpm --cases 1000
cmake_minimum_required(VERSION 3.20)
project(mouthpiece_fuzz_wasm LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(MOUTHPIECE_WEB_DIST "${CMAKE_BINARY_DIR}/web-dist" CACHE PATH "unused here")
add_subdirectory(../../.. mouthpiece EXCLUDE_FROM_ALL)
add_subdirectory(.. fuzz)
