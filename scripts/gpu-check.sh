#!/usr/bin/env bash
# On a machine with an NVIDIA GPU: builds the CUDA backend, runs the tests there (the CPU/CUDA
# agreement tests run only where a GPU is present), and benchmarks the full loop on the GPU and
# the CPU at three resolutions with the default curtain and a 1M-triangle curtain.
# Writes everything under $OUT (default: gpu-check/), with a summary in summary.txt.
# Meant to finish in under 8 minutes on a fresh machine with the dependencies installed. Where
# they are not (a machine that cannot fetch them), build build-gpu/ elsewhere with
# scripts/gpu-prebuild.sh and carry it: this script then runs the prebuilt tree.
set -uo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-gpu-check}
mkdir -p "$out"
jobs=$(nproc)
summary="$out/summary.txt"
: >"$summary"
log() { echo "$*" | tee -a "$summary"; }

nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader >>"$summary" 2>&1 || log "nvidia-smi failed"

if [ -f build-gpu/PREBUILT ]; then
  # The tests name files by the paths of the checkout they were built in: that path must lead here
  built_in=$(cat build-gpu/PREBUILT)
  if [ "$(cd "$built_in" 2>/dev/null && pwd -P)" != "$(pwd -P)" ]; then
    [ -e "$built_in" ] && { log "build-gpu/ was built in $built_in, which is another folder here"; exit 1; }
    mkdir -p "$(dirname "$built_in")" && ln -s "$PWD" "$built_in" || { log "cannot link $built_in here"; exit 1; }
  fi
  export LD_LIBRARY_PATH=$PWD/build-gpu/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
  log "== prebuilt CUDA backend (scripts/gpu-prebuild.sh in $built_in)"
else
  log "== build (CUDA backend on)"
  cmake -S . -B build-gpu -G Ninja -DSHEER_CUDA=ON -DSHEER_VIEWER=OFF >"$out/configure.log" 2>&1 ||
    { log "configure failed (see configure.log; without the dependencies, carry a scripts/gpu-prebuild.sh tree)"; exit 1; }
  cmake --build build-gpu -j"$jobs" >"$out/build.log" 2>&1 || { log "build failed (see build.log)"; tail -30 "$out/build.log"; exit 1; }
fi

log "== tests (CPU/CUDA agreement tests run here)"
OMP_WAIT_POLICY=passive ctest --test-dir build-gpu -j"$jobs" --output-on-failure -E 'Viewer' >"$out/tests.log" 2>&1
log "$(grep -E 'tests passed|tests failed' "$out/tests.log")"
grep -E 'Cuda|CUDA' "$out/tests.log" | grep -E 'Passed|Failed|Skipped' >>"$summary"

log "== benchmarks (median ms per stage; frames rebuilt every frame)"
for curtain in 100x64 1000x500; do
  for size in 320x320 1280x720 1920x1080; do
    w=${size%x*}
    h=${size#*x}
    for backend in cuda cpu; do
      frames=30
      [ "$backend" = cpu ] && [ "$curtain" = 1000x500 ] && frames=3
      [ "$backend" = cpu ] && [ "$size" != 320x320 ] && frames=3
      name="bench-$backend-$curtain-$size.json"
      timeout 120 build-gpu/sheer bench --backend "$backend" --curtain "$curtain" --width "$w" --height "$h" \
        --depth 4 --frames "$frames" --warmup 2 --json >"$out/$name" 2>"$out/$name.err"
      # The backend that ran: without a GPU a CUDA request falls back to the CPU
      fps=$(python3 -c "import json; d = json.load(open('$out/$name')); print(round(d['fps'], 2), 'fps on', d['backend'])" \
        2>/dev/null || echo failed)
      log "$backend curtain $curtain $size: $fps"
    done
  done
done
log "== done"
