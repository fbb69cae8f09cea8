#!/usr/bin/env bash
# Long runs: a million-triangle fan through the kd-tree (the test disabled in CI), then FRAMES
# frames (default 10000) of the full loop (cloth, kd-tree rebuild, trace) of the default scene at
# 32x32 pixels, trace depth 4, through `sheer bench --check`, which fails (exit 1) when a pixel or
# the cloth turns non-finite or resident memory grows more than 8 MiB after 100 warm-up frames.
# BUILD names the build folder (default build; sheer and test_robustness are built when absent).
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-10000}
build=${BUILD:-build}
export OMP_WAIT_POLICY=passive

if [ ! -x "$build/sheer" ] || [ ! -x "$build/tests/test_robustness" ]; then
  cmake -S . -B "$build" -G Ninja >/dev/null
  cmake --build "$build" --target sheer test_robustness
fi

echo "== A million-triangle fan around one vertex"
"$build/tests/test_robustness" --gtest_also_run_disabled_tests --gtest_filter='DegenerateGeometry.*'

echo "== $frames frames of the loop at 32x32, depth 4"
start=$(date +%s)
"$build/sheer" bench --width 32 --height 32 --depth 4 --warmup 100 --frames "$frames" --check
echo "long run: $frames frames (+100 warm-up) in $(($(date +%s) - start)) s; memory flat, no NaN"
