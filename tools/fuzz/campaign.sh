#!/usr/bin/env bash
# Fuzz campaigns over CRC-valid structured mutations (tools/fuzz/mutator.cpp)
# of the fuzz seed: the shipped model plus a VTLN section (tools/fuzz/hostile.mjs
# --seed), so every loader is reached. The same cases (seed, index) run natively under
# AddressSanitizer + UBSan (build/asan) and as WebAssembly in Node
# (build/wasm), after the hostile files of tools/fuzz/hostile.mjs are
# replayed; then libFuzzer, coverage-guided from the shipped model. Face files
# the same way (natively and in WASM): mutations of a face made by `mouthpiece
# face` from a grid-multi clip, each attached to the shipped model and drawn.
#
#   tools/fuzz/campaign.sh --ci             what tools/test.sh runs (a few minutes)
#   tools/fuzz/campaign.sh CASES [SEED] [SECONDS]
#                                           the long campaign: CASES cases each (at most SECONDS
#                                           each), natively and in WASM, from the lite seed
# Builds first: tools/build.sh asan and tools/build.sh wasm; ../shared (or
# $MOUTHPIECE_SHARED) for the face's clip. Saves any failing
# file under build/fuzz-findings/. Exit status 1 on any crash, hang (> 10 s CPU),
# silent NaN or out-of-memory.
set -euo pipefail
cd "$(dirname "$0")/../.."
findings=build/fuzz-findings
mkdir -p "$findings"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
hostile=$work/hostile model=$work/seed.mpm face=$work/seed.mpf
node tools/fuzz/hostile.mjs "$hostile" >/dev/null
node tools/fuzz/hostile.mjs --seed "$model"
shared=${MOUTHPIECE_SHARED:-../shared}
build/asan/src/cli/mouthpiece face "$shared/data/grid-multi/lbax4n.mpg" -o "$face" >/dev/null 2>&1 ||
  { echo "could not make the face seed from $shared/data/grid-multi/lbax4n.mpg"; exit 1; }

if [ "${1:-}" = --ci ]; then
  # A new day, new cases (the run says which); at most 5 minutes each on a busy machine.
  cases=1500 seed=$(( $(date +%s) / 86400 )) seconds=300
  face_seconds=120  # a face case takes about 1.7 s under the sanitizers (attaching it synthesises)
  libfuzzer_runs=300
else
  cases=${1:?usage: campaign.sh --ci | CASES [SEED] [SECONDS]} seed=${2:-1} seconds=${3:-0} face_seconds=${3:-0}
  libfuzzer_runs=$(( cases / 10 ))
  node tools/fuzz/hostile.mjs --seed "$model" --lite  # cheaper cases, the same code paths
fi

# Native, under the sanitizers. A report aborts the process: the driver names
# the case first (replay: --first I --cases 1).
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:allocator_may_return_null=1:max_allocation_size_mb=2048
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
echo "-- native (AddressSanitizer + UBSan): $cases cases, seed $seed"
build/asan/tools/fuzz/mp_fuzz "$model" --seed "$seed" --cases "$cases" --seconds "$seconds" --save-dir "$findings" \
  --replay "$hostile"/*.mpm

echo "-- WASM (Node): $cases cases, seed $seed"
node build/wasm/tools/fuzz/mp_fuzz.cjs "$model" --seed "$seed" --cases "$cases" --seconds "$seconds" --save-dir "$findings" \
  --replay "$hostile"/*.mpm

echo "-- faces, native (AddressSanitizer + UBSan): at most $cases cases, seed $seed"
build/asan/tools/fuzz/mp_fuzz "$face" --face-on models/grid-s1.mpm --seed "$seed" --cases "$cases" \
  --seconds "$face_seconds" --save-dir "$findings"

echo "-- faces, WASM (Node): at most $cases cases, seed $seed"
node build/wasm/tools/fuzz/mp_fuzz.cjs "$face" --face-on models/grid-s1.mpm --seed "$seed" --cases "$cases" \
  --seconds "$face_seconds" --save-dir "$findings"

echo "-- libFuzzer (coverage-guided, AddressSanitizer + UBSan): $libfuzzer_runs runs"
corpus=$work/corpus
mkdir "$corpus"
cp "$model" "$corpus/"
status=0
build/asan/tools/fuzz/mp_fuzz_libfuzzer -runs="$libfuzzer_runs" -max_len=4000000 -timeout=10 \
  -rss_limit_mb=4096 -malloc_limit_mb=2048 -seed="$seed" -print_final_stats=1 \
  -artifact_prefix="$findings/" "$corpus" >"$findings/libfuzzer.log" 2>&1 || status=$?
grep -E '^(#[0-9]+ +DONE|stat::number_of_executed_units|stat::peak_rss_mb|==[0-9]+==|SUMMARY|mp_fuzz|Done)' \
  "$findings/libfuzzer.log" || true
[ "$status" -eq 0 ] || echo "libFuzzer failed (status $status): $findings/libfuzzer.log"
exit "$status"
