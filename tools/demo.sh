#!/usr/bin/env bash
# The main job. For now: the audio front end on a GRID sentence, printing the
# 25 Hz model features (the browser demo replaces this as the project grows).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh native
shared=${MOUTHPIECE_SHARED:-../shared}
clip=${1:-$shared/data/grid-s1/video/bbaf2n.mpg}
mkdir -p out
build/native/src/cli/mouthpiece mfcc "$clip" --preset model -o out/demo-mfcc.csv
echo "wrote out/demo-mfcc.csv ($(($(wc -l < out/demo-mfcc.csv) - 1)) frames at 25 Hz)"
head -3 out/demo-mfcc.csv
