#!/usr/bin/env bash
# Installs what Sheer needs, builds it with warnings as errors (the CUDA backend too when nvcc
# is found), runs every test, checks formatting, then runs the unit tests again under
# AddressSanitizer and UndefinedBehaviorSanitizer, and fuzzes the scene loaders for a minute each.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc)}
# Test programs run side by side; idle workers (the CPU team's, OpenMP's) must not spin on the cores the others need.
export OMP_WAIT_POLICY=passive

bash scripts/install-deps.sh

echo "== Build (Release, warnings as errors)"
cmake -S . -B build -G Ninja -DSHEER_WERROR=ON >/dev/null
cmake --build build -j"$jobs"

echo "== Tests"
xvfb-run -a -s "-screen 0 1600x900x24" ctest --test-dir build --output-on-failure -j"$jobs"

echo "== Format"
git ls-files '*.cpp' '*.h' '*.cu' | xargs clang-format --dry-run --Werror

echo "== Unit tests under ASan + UBSan"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHEER_CUDA=OFF -DSHEER_WERROR=ON \
  -DSHEER_SANITIZE=ON -DSHEER_VIEWER=OFF -DSHEER_BENCHMARKS=OFF >/dev/null
cmake --build build-asan -j"$jobs"
ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:suppressions=$PWD/tests/ubsan.supp \
  ctest --test-dir build-asan --output-on-failure -j"$jobs" -LE app

echo "== Fuzzing the OBJ/MTL loader and the scene parser (libFuzzer, 60 s each)"
cmake -S . -B build-fuzz-ci -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang -DSHEER_FUZZ=ON \
  -DSHEER_CUDA=OFF -DSHEER_VIEWER=OFF -DSHEER_BENCHMARKS=OFF -DSHEER_TESTS=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build-fuzz-ci -j"$jobs" --target obj_fuzz scene_fuzz
for name in obj scene; do
  # From a copy of the seed corpus, so the repository stays clean; a crash input lands in build-fuzz-ci/
  corpus=$(mktemp -d)
  cp tests/fuzz/corpus/$name/* "$corpus"
  if ! build-fuzz-ci/tests/fuzz/${name}_fuzz "$corpus" -max_total_time=60 -timeout=10 -rss_limit_mb=4096 \
    -artifact_prefix=build-fuzz-ci/${name}_ >build-fuzz-ci/${name}_fuzz.log 2>&1; then
    tail -n 60 build-fuzz-ci/${name}_fuzz.log
    echo "${name}_fuzz failed: its input is build-fuzz-ci/${name}_crash-* (or _timeout-*, _oom-*, _leak-*)"
    exit 1
  fi
  tail -n 1 build-fuzz-ci/${name}_fuzz.log
  rm -rf "$corpus"
done

echo "All checks passed."
