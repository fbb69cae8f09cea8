// The kd-tree over the scene's triangles (DESIGN.md section 3): the compact node format both
// builders write, the Zhou et al. 2008 builder that runs every frame, and the reference SAH
// builder used to judge its quality.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include "base/math.h"
#include "base/parallel.h"
#include "scene/buffers.h"
#include "scene/scene.h"

namespace sheer {

// Cost constants of Eq. (6), shared by both builders: C_i = 1 per triangle test, C_ts per
// traversal step, chosen by timing the frame loop (docs/kdtree.md).
constexpr float kIntersectCost = 1.0f;
constexpr float kTraversalCost = 1.5f;
// Large nodes hold more than T triangles; small nodes fit a 64-bit triangle mask.
constexpr uint32_t kLargeNodeSize = 64;
// Empty-space cutting threshold Ce (fraction of the node's extent).
constexpr float kEmptySpaceRatio = 0.25f;
// No root-to-leaf path is longer than this (bounds the traversal stack).
constexpr int kMaxTreeDepth = 60;

// 8-byte node, preorder: the left child follows its parent, the right child is named.
// bits & 3: split axis 0..2, or 3 for a leaf. bits >> 2: right child index, or leaf triangle count.
// data: split position (float bits), or offset of the leaf's triangles in the index list.
struct KdNode {
  uint32_t bits;
  uint32_t data;

  SHEER_CPU_GPU bool IsLeaf() const { return (bits & 3u) == 3u; }
  SHEER_CPU_GPU int Axis() const { return int(bits & 3u); }
  SHEER_CPU_GPU uint32_t RightChild() const { return bits >> 2; }
  SHEER_CPU_GPU uint32_t TriangleCount() const { return bits >> 2; }
  SHEER_CPU_GPU uint32_t TriangleOffset() const { return data; }
  SHEER_CPU_GPU float Split() const {
    float f;
    memcpy(&f, &data, sizeof(f));
    return f;
  }
  SHEER_CPU_GPU static KdNode Interior(int axis, float split, uint32_t right) {
    KdNode n;
    n.bits = uint32_t(axis) | (right << 2);
    memcpy(&n.data, &split, sizeof(split));
    return n;
  }
  SHEER_CPU_GPU static KdNode Leaf(uint32_t count, uint32_t offset) {
    KdNode n;
    n.bits = 3u | (count << 2);
    n.data = offset;
    return n;
  }
};
static_assert(sizeof(KdNode) == 8, "KdNode must stay 8 bytes");

// What traversal kernels read: raw pointers into the backend's memory.
struct KdTreeView {
  const KdNode* nodes = nullptr;
  const uint32_t* indices = nullptr;
  Aabb bounds;
  uint32_t node_count = 0;
  uint32_t index_count = 0;
};

// Statistics of one build (times in milliseconds).
struct KdBuildStats {
  double init_ms = 0, large_ms = 0, small_ms = 0, output_ms = 0, total_ms = 0;
  uint32_t triangles = 0;
  uint32_t nodes = 0;
  uint32_t leaves = 0;
  uint32_t depth = 0;
  uint64_t references = 0;  // triangle indices in leaves
  double refs_per_triangle = 0;
  double sah_cost = 0;        // sum over nodes of area-weighted costs, relative to the root
  uint32_t large_levels = 0;  // breadth-first levels of the large-node stage
  uint32_t small_roots = 0;   // nodes handed to the small-node stage
};

template <class B>
struct KdTree {
  template <class T>
  using Vector = typename B::template Vector<T>;
  Vector<KdNode> nodes;
  Vector<uint32_t> indices;
  Aabb bounds;
  KdBuildStats stats;

  KdTreeView View() const {
    KdTreeView v;
    v.nodes = Data(nodes);
    v.indices = Data(indices);
    v.bounds = bounds;
    v.node_count = uint32_t(nodes.size());
    v.index_count = uint32_t(indices.size());
    return v;
  }
};

template <class B>
struct ZhouBuffers;

// Zhou, Hou, Wang, Guo 2008: breadth-first large-node stage (empty-space cutting, else a binned
// SAH plane over three axes where the paper takes the spatial median; clipped duplicates),
// small-node stage (exact SAH over 64-bit masks), preorder output. Keeps its work buffers between
// frames.
template <class B>
class ZhouBuilder {
 public:
  ZhouBuilder();
  ~ZhouBuilder();
  ZhouBuilder(const ZhouBuilder&) = delete;
  ZhouBuilder& operator=(const ZhouBuilder&) = delete;

  void Build(const TriangleView& tris, KdTree<B>* tree);

  // Perfect splits in the small-node stage: triangles whose small-root box leaves a node's cell are
  // clipped to it and scored with their exact boxes. Off, the candidates are the boxes clipped
  // once at the small root (Zhou et al.): a little worse SAH, a several times cheaper small stage
  // on a dense curtain (docs/kdtree.md), so the per-frame rebuild runs without them.
  bool perfect_splits = false;

  // The tree's shape in its stats (leaves, depth, references, SAH cost; a host copy and a walk of
  // every node, which also checks the preorder layout). The frame loop, which reads none of it,
  // turns it off; the stage times and the node count are kept either way.
  bool shape_statistics = true;

 private:
  std::unique_ptr<ZhouBuffers<B>> buffers_;
};

// Reference builder (host memory): full-sweep SAH with perfect splits (triangles clipped to
// each node), Wald and Havran 2006, with the same cost constants and node format.
void BuildReferenceKdTree(const TriangleView& tris, KdTree<CpuBackend>* tree);

// Shape of a tree in host memory: leaves, depth, references, SAH cost; throws sheer::Error
// when the node array is not a well-formed preorder tree.
struct KdTreeShape {
  uint32_t leaves = 0;
  uint32_t depth = 0;
  uint64_t references = 0;
  double sah_cost = 0;
};
KdTreeShape AnalyzeKdTree(const KdNode* nodes, uint32_t node_count, uint32_t index_count, const Aabb& bounds);

// Builds the Zhou tree of host triangles `repeat` times on the CUDA backend and copies the last
// tree back; build_ms gets each build's time. Throws sheer::Error in builds without CUDA.
void BuildZhouOnCuda(const Triangles& tris, int repeat, bool perfect_splits, KdTree<CpuBackend>* tree,
                     std::vector<double>* build_ms);

// Copies a tree's nodes and indices to host memory.
template <class B>
void CopyToHost(const KdTree<B>& tree, KdTree<CpuBackend>* host) {
  host->nodes = tree.nodes;
  host->indices = tree.indices;
  host->bounds = tree.bounds;
  host->stats = tree.stats;
}

}  // namespace sheer
