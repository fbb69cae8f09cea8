#!/usr/bin/env bash
# Installs what Sheer needs, builds it, and renders the default scene: five seconds of the
# curtain in the wind, as out/curtain.mp4 (and a still, out/curtain.png).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc)}

bash scripts/install-deps.sh
cmake -S . -B build -G Ninja >/dev/null
cmake --build build -j"$jobs" --target sheer

mkdir -p out
build/sheer render --out out/curtain.png
build/sheer render --frames 0:150 --out out/frames/curtain.png --video out/curtain.mp4
echo "Wrote out/curtain.png and out/curtain.mp4"
