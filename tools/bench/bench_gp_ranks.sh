#!/usr/bin/env bash
# The SGPLVM fit's time per iteration against frames and ranks: plain, then
# under mpirun with 1, 2 and 4 ranks (more ranks than cores oversubscribe).
# Usage: tools/bench/bench_gp_ranks.sh [iterations] [frames...]
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=build/native/tools/bench/bench_gp_ranks
[ -x "$bin" ] || { echo "bench_gp_ranks: $bin not found (bash tools/build.sh native)" >&2; exit 1; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # OpenMPI refuses root without them
echo "$(nproc) cores"
"$bin" "$@"
for ranks in 1 2 4; do
  mpirun -np "$ranks" --oversubscribe --bind-to none "$bin" "$@" | tail -n +2
done
