#!/usr/bin/env bash
# Runs every test: installs what is missing, builds native + WASM, then the
# native suite (ctest) and the JavaScript/WASM suite (node --test).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh all
export MOUTHPIECE_SHARED=${MOUTHPIECE_SHARED:-$(cd .. && pwd)/shared}

echo "== native tests (ctest)"
ctest --test-dir build/native --output-on-failure -j"$(nproc)"

echo "== JavaScript / WASM tests (node --test)"
node --test tests/js/*.test.mjs
