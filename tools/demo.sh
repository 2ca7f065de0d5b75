#!/usr/bin/env bash
# The main job: the browser demo on the shipped model (microphone, audio files,
# sample GRID sentences), served on http://127.0.0.1:$PORT (default 8080).
# With --cli (no browser at hand) the same pipeline runs from the command line:
# a held-out GRID sentence's audio -> models/grid-s1.mpm -> out/demo.mp4 (the
# real video beside the synthesised face, with the sound) and out/demo-landmarks.csv.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
if [ "${1:-}" = "--cli" ]; then
  bash tools/build.sh native
  shared=${MOUTHPIECE_SHARED:-../shared}
  clip=${2:-$shared/data/grid-s1/video/bbaz4n.mpg}
  mkdir -p out
  build/native/src/cli/mouthpiece synth models/grid-s1.mpm "$clip" \
    -o out/demo.mp4 --side-by-side "$clip" --landmarks out/demo-landmarks.csv
  echo "wrote out/demo.mp4 (original | synthesised, with sound) and out/demo-landmarks.csv"
else
  bash tools/build.sh wasm
  exec npm start
fi
