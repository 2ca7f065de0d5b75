#!/usr/bin/env bash
# Runs every test: installs what is missing, builds native + WASM, then the
# native suite (ctest), the JavaScript/WASM suite and the end-to-end browser
# tests (node --test, headless Chromium).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh all
export MOUTHPIECE_SHARED=${MOUTHPIECE_SHARED:-$(cd .. && pwd)/shared}

echo "== native tests (ctest)"
ctest --test-dir build/native --output-on-failure -j"$(nproc)"

echo "== JavaScript / WASM tests (node --test)"
node --test tests/js/*.test.mjs

echo "== browser end-to-end tests (node --test, headless Chromium)"
node --test tests/e2e/server.test.mjs tests/e2e/renderer.test.mjs tests/e2e/demo.test.mjs tests/e2e/demo-controls.test.mjs tests/e2e/embed.test.mjs tests/e2e/latency.test.mjs
