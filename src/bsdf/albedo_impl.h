// MeasureAlbedo<B>: one kernel over (direction, chunk of samples), summed on the host in order.
#pragma once

#include "base/rng.h"
#include "bsdf/albedo.h"
#include "bsdf/bsdf.h"

namespace sheer {

template <class B>
std::vector<Albedo> MeasureAlbedo(const Material& m, const std::vector<Vec3>& wo, int64_t samples) {
  constexpr int64_t kChunks = 64;
  int64_t count = int64_t(wo.size());
  int64_t per_chunk = (samples + kChunks - 1) / kChunks;
  int64_t total = per_chunk * kChunks;
  thrust::host_vector<Vec3> wo_host(wo.begin(), wo.end());
  typename B::template Vector<Vec3> wo_dev = wo_host;
  typename B::template Vector<Vec3> sums(size_t(count * kChunks * 3));
  const Vec3* wo_ptr = Data(wo_dev);
  Vec3* out = Data(sums);
  ParallelFor<B>("MeasureAlbedo", count * kChunks, [=] SHEER_CPU_GPU(int64_t i) {
    // The lobe choice stratified over all samples of a direction, the rest independent.
    int64_t dir = i / kChunks, chunk = i % kChunks;
    Rng rng(uint64_t(i) * 0x9e3779b97f4a7c15ull + 1, 3);
    Vec3 w = wo_ptr[dir];
    Vec3 reflected, transmitted, delta;
    for (int64_t k = chunk * per_chunk; k < (chunk + 1) * per_chunk; ++k) {
      float u[3] = {FMin((float(k) + rng.Uniform()) / float(total), 0.99999994f), rng.Uniform(), rng.Uniform()};
      BsdfSample s = SampleBsdf(m, w, u[0], u[1], u[2]);
      if (!(s.pdf > 0)) continue;
      if (s.delta)
        delta += s.weight;
      else if (s.wi.z * w.z > 0)
        reflected += s.weight;
      else
        transmitted += s.weight;
    }
    out[3 * i + 0] = reflected;
    out[3 * i + 1] = transmitted;
    out[3 * i + 2] = delta;
  });
  thrust::host_vector<Vec3> host = sums;
  std::vector<Albedo> result(static_cast<size_t>(count));
  for (int64_t d = 0; d < count; ++d) {
    Albedo& a = result[size_t(d)];
    for (int64_t c = 0; c < kChunks; ++c) {
      size_t base = size_t(3 * (d * kChunks + c));
      a.reflected += host[base] / float(total);
      a.transmitted += host[base + 1] / float(total);
      a.delta += host[base + 2] / float(total);
    }
  }
  return result;
}

}  // namespace sheer
