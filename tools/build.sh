#!/usr/bin/env bash
# Builds the native tools and tests (build/native) and the WebAssembly module
# (build/wasm; CMake writes it to web/dist/). Usage: tools/build.sh [native|wasm|all]
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-all}
jobs=$(nproc)

if [ "$what" = native ] || [ "$what" = all ]; then
  cmake -S . -B build/native -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build/native -j"$jobs"
fi

if [ "$what" = wasm ] || [ "$what" = all ]; then
  # Debian's emscripten needs its acorn from /usr/share/nodejs; emcmake's default
  # test emulator flag is rejected by Node 20 (see the toolchain notes in README).
  export NODE_PATH=/usr/share/nodejs
  emcmake cmake -S . -B build/wasm -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CROSSCOMPILING_EMULATOR=/usr/bin/node >/dev/null
  cmake --build build/wasm -j"$jobs"
fi
