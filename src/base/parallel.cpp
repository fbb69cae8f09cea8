#include "base/parallel.h"

#include <omp.h>
#include <cstdio>
#include <cstring>

#include "base/error.h"

namespace sheer {

namespace {
int g_threads = 0;
}

int SetThreadCount(int threads) {
  if (threads < 0) throw Error("--threads must be 0 (all cores) or more, got " + std::to_string(threads));
  g_threads = threads > 0 ? threads : omp_get_num_procs();
  omp_set_num_threads(g_threads);
  return g_threads;
}

int ThreadCount() { return g_threads > 0 ? g_threads : omp_get_max_threads(); }

#if !SHEER_HAS_CUDA
bool CudaBackendBuilt() { return false; }
int CudaDeviceCount() { return 0; }
#endif

BackendKind ChooseBackend(const char* requested) {
  if (std::strcmp(requested, "cpu") == 0) return BackendKind::kCpu;
  if (std::strcmp(requested, "cuda") != 0)
    throw Error(std::string("unknown backend '") + requested + "' (expected cpu or cuda)");
  if (!CudaBackendBuilt()) {
    std::fprintf(stderr, "sheer: this build has no CUDA backend (nvcc was not found); using the CPU\n");
    return BackendKind::kCpu;
  }
  if (CudaDeviceCount() == 0) {
    std::fprintf(stderr, "sheer: no CUDA device found; using the CPU\n");
    return BackendKind::kCpu;
  }
  return BackendKind::kCuda;
}

const char* BackendName(BackendKind kind) { return kind == BackendKind::kCuda ? "cuda" : "cpu"; }

}  // namespace sheer
