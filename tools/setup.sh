#!/usr/bin/env bash
# Installs what mouthpiece needs to build, test and run on a fresh Debian 12
# machine. Idempotent: installs only what is missing, and re-runs `npm ci`
# only when package-lock.json changed.
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libkissfft-dev libstb-dev libgtest-dev libsndfile1-dev
  libdlib-dev libdlib-data ffmpeg nlohmann-json3-dev libcli11-dev libtorch-dev
  libopenmpi-dev openmpi-bin
  pocketsphinx-en-us
  emscripten chromium
  clang libclang-rt-14-dev
)

missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

command -v node >/dev/null || { echo "setup: Node.js 20 or newer is required" >&2; exit 1; }
node_major=$(node -p 'process.versions.node.split(".")[0]')
[ "$node_major" -ge 20 ] || { echo "setup: Node.js 20 or newer is required (found $(node --version))" >&2; exit 1; }

if [ -f package-lock.json ]; then
  stamp=node_modules/.mouthpiece-lock
  want=$(sha256sum package-lock.json | cut -d' ' -f1)
  if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
    echo "setup: npm ci"
    npm ci --no-audit --no-fund --loglevel=error
    echo "$want" > "$stamp"
  fi
fi
