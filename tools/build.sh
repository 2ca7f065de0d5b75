#!/usr/bin/env bash
# Builds the native tools and tests (build/native) and the WebAssembly module
# (build/wasm; CMake writes it to web/dist/, and the fuzz driver for Node to
# build/wasm/tools/fuzz/mp_fuzz.cjs). Usage: tools/build.sh [native|wasm|all|asan]
#   asan: clang with AddressSanitizer + UBSan and libFuzzer (build/asan), only
#         the targets the sanitizer runs need: the fuzzers, the CLI, the tests.
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-all}
jobs=$(nproc)

if [ "$what" = native ] || [ "$what" = all ]; then
  cmake -S . -B build/native -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build/native -j"$jobs"
fi

if [ "$what" = asan ]; then
  CC=clang CXX=clang++ cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DMOUTHPIECE_ASAN=ON -DMOUTHPIECE_LIBFUZZER=ON >/dev/null
  cmake --build build/asan -j"$jobs" --target mp_fuzz mp_fuzz_libfuzzer mouthpiece mp_tests
fi

if [ "$what" = wasm ] || [ "$what" = all ]; then
  # Debian's emscripten needs its acorn from /usr/share/nodejs; emcmake's default
  # test emulator flag is rejected by Node 20 (see the toolchain notes in README).
  export NODE_PATH=/usr/share/nodejs
  emcmake cmake -S . -B build/wasm -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CROSSCOMPILING_EMULATOR=/usr/bin/node >/dev/null
  cmake --build build/wasm -j"$jobs"
fi
