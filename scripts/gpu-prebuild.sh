#!/usr/bin/env bash
# Builds the CUDA backend into build-gpu/ on a machine with nvcc and Sheer's dependencies (no GPU
# needed), for a GPU machine that cannot fetch them: the programs, the tests and their CTest files,
# and the shared libraries they load beyond the C and C++ runtimes, with the objects left out.
# Carry build-gpu/ beside the checkout to the GPU machine and run scripts/gpu-check.sh there; it
# finds the prebuilt tree (build-gpu/PREBUILT) and skips the build.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH=$PATH:/usr/local/cuda/bin
command -v nvcc >/dev/null || { echo "$0: nvcc not found: the CUDA backend cannot be built here" >&2; exit 1; }
rm -f build-gpu/PREBUILT
cmake -S . -B build-gpu -G Ninja -DCMAKE_BUILD_TYPE=Release -DSHEER_CUDA=ON -DSHEER_VIEWER=OFF -DSHEER_EMBREE=OFF \
  -DSHEER_BENCHMARKS=OFF >/dev/null
cmake --build build-gpu -j"${JOBS:-$(nproc)}"

# What runs stays: the objects, static libraries and build files go (a later run builds afresh)
find build-gpu \( -name '*.o' -o -name '*.a' -o -name '*.ninja' -o -name '.ninja_*' \) -delete
programs=(build-gpu/sheer)
for t in build-gpu/tests/test_*; do
  [ -f "$t" ] && [ -x "$t" ] && programs+=("$t")
done
strip "${programs[@]}"
mkdir -p build-gpu/lib
for lib in $(ldd "${programs[@]}" | awk '/=> \// {print $3}' | sort -u); do
  case $(basename "$lib") in
    libc.so* | libm.so* | libpthread.so* | libdl.so* | librt.so* | ld-linux* | libstdc++.so* | libgcc_s.so*) ;;
    *) cp -L "$lib" build-gpu/lib/ ;;
  esac
done
# The tests name files by the absolute paths of this checkout; gpu-check.sh links them to its own
echo "$PWD" >build-gpu/PREBUILT
echo "build-gpu/ prebuilt for $(git rev-parse --short HEAD 2>/dev/null || echo 'this tree'): $(du -sh build-gpu | cut -f1)" \
  "(carry it beside the checkout, at most 64 MiB with the tree)"
