#!/usr/bin/env bash
# Installs what Sheer needs, builds it with warnings as errors (the CUDA backend too when nvcc
# is found), runs every test, checks formatting, then runs the unit tests again under
# AddressSanitizer and UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc)}
# Test programs run side by side; idle OpenMP workers must not spin on the cores the others need.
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

echo "All checks passed."
