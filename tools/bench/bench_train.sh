#!/usr/bin/env bash
# Training cost of the shared GP-LVM at the paper's scale (50 sequences, ~3,750
# frames) and far past it (400 sequences, ~30,000 frames, sparse FITC), on the
# training split. Prints wall time, frames and the final objective per run.
# Usage: tools/bench/bench_train.sh CORPUS AAM [extra train options...]
set -euo pipefail
cd "$(dirname "$0")/../.."
corpus=${1:?usage: bench_train.sh CORPUS AAM [train options]}
aam=${2:?usage: bench_train.sh CORPUS AAM [train options]}
shift 2
bin=${MOUTHPIECE_BIN:-build/native/src/cli/mouthpiece}
[ -x "$bin" ] || { echo "bench_train: $bin not found (bash tools/build.sh native, or set MOUTHPIECE_BIN)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '%-10s %-8s %-10s %-14s %s\n' sequences frames wall_s final_objective options
for n in 50 400; do
  log="$out/train-$n.log"
  start=$(date +%s.%N)
  "$bin" train "$corpus" --aam "$aam" --clips models/splits/train.txt --first "$n" -o "$out/m$n.mpm" "$@" 2>"$log"
  end=$(date +%s.%N)
  frames=$("$bin" info "$out/m$n.mpm" | sed -n 's/ *info\/training_frames = //p')
  objective=$("$bin" info "$out/m$n.mpm" | sed -n 's/ *info\/final_objective = //p')
  printf '%-10s %-8s %-10.1f %-14s %s\n' "$n" "$frames" "$(awk "BEGIN{print $end - $start}")" "$objective" "$*"
done
