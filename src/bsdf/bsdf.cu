// The CUDA instantiation of the albedo measurement.
#include "base/parallel_cuda.h"
#include "bsdf/albedo_impl.h"

namespace sheer {

std::vector<Albedo> MeasureAlbedoCuda(const Material& m, const std::vector<Vec3>& wo, int64_t samples) {
  return MeasureAlbedo<CudaBackend>(m, wo, samples);
}

}  // namespace sheer
