// The CUDA instantiation of the Zhou et al. 2008 builder.
#include "base/parallel_cuda.h"
#include "kdtree/zhou_impl.h"

namespace sheer {

template class ZhouBuilder<CudaBackend>;

void BuildZhouOnCuda(const Triangles& tris, int repeat, bool perfect_splits, KdTree<CpuBackend>* tree,
                     std::vector<double>* build_ms) {
  TriangleBuffers<CudaBackend> buffers;
  buffers.Upload(tris);
  ZhouBuilder<CudaBackend> builder;
  builder.perfect_splits = perfect_splits;
  KdTree<CudaBackend> device_tree;
  for (int i = 0; i < repeat; ++i) {
    builder.Build(buffers.View(), &device_tree);
    build_ms->push_back(device_tree.stats.total_ms);
  }
  CopyToHost(device_tree, tree);
}

}  // namespace sheer
