#!/usr/bin/env bash
# Runs every test: installs what is missing, builds native + WASM + the
# sanitizer build, then the native suite (ctest), the loaders' tests under
# AddressSanitizer + UBSan, a bounded fuzz run (natively under the sanitizers
# and in WASM), the JavaScript/WASM suite and the end-to-end tests (node
# --test; the browser ones in headless Chromium).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh all
bash tools/build.sh asan
export MOUTHPIECE_SHARED=${MOUTHPIECE_SHARED:-$(cd .. && pwd)/shared}

echo "== native tests (ctest)"
ctest --test-dir build/native --output-on-failure -j"$(nproc)"

echo "== loaders and synthesis under AddressSanitizer + UBSan"
# A report stops the test (-fno-sanitize-recover); leaks fail it too.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 build/asan/tests/native/mp_tests \
  --gtest_filter="$(cat tools/fuzz/sanitizer-tests.txt | grep -v '^#' | paste -sd:)"

echo "== fuzzing (bounded; tools/fuzz/README.md has the long campaign)"
bash tools/fuzz/campaign.sh --ci

echo "== JavaScript / WASM tests (node --test)"
node --test tests/js/*.test.mjs

echo "== end-to-end tests (node --test; the browser ones in headless Chromium)"
npm run --silent test:e2e  # the list of files is package.json's
