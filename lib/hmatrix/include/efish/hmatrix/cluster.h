// Cluster trees and the block partition of a hierarchical matrix (docs/hmatrix.md): points split
// recursively at the median of their bounding box's longest side down to leaves of at most
// `leaf_size`; a block (tau, sigma) is admissible (stored at low rank) when
// min(diam tau, diam sigma) <= eta dist(tau, sigma), the boxes those of the elements' extents.
#pragma once

#include <span>
#include <vector>

#include "efish/core/types.h"

namespace efish::hmatrix {

/// An axis-aligned box.
struct Box {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  void Add(const Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void Add(const Box& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  double Diameter() const { return (hi - lo).norm(); }
  /// The distance between the two boxes (0 when they touch or overlap).
  double Distance(const Box& b) const {
    return (lo - b.hi).cwiseMax(b.lo - hi).cwiseMax(0.0).norm();
  }
};

struct ClusterTree {
  struct Node {
    int begin = 0, end = 0;  ///< positions [begin, end) in `order`
    Box box;                 ///< of the elements' extents
    int left = -1, right = -1;
    bool Leaf() const { return left < 0; }
    int size() const { return end - begin; }
  };
  std::vector<Node> nodes;    ///< nodes[0] is the root (absent for no elements)
  std::vector<int> order;     ///< order[k]: the element at position k
  std::vector<int> position;  ///< position[e]: where element e stands

  int size() const { return static_cast<int>(order.size()); }

  /// Splits by the points (one per element, e.g. centroids); `extents[e]` bounds element e.
  static ClusterTree Build(std::span<const Vec3> points, std::span<const Box> extents,
                           int leaf_size);
};

/// One block of the partition: rows [row0, row0 + rows) of the row tree's order, columns
/// [col0, col0 + cols) of the column tree's.
struct BlockIndex {
  int row_node = 0, col_node = 0;
  int row0 = 0, rows = 0, col0 = 0, cols = 0;
  bool admissible = false;
};

/// The partition: every (row, column) pair lies in exactly one block. Both leaves: dense; one
/// leaf: the other node is split.
std::vector<BlockIndex> Partition(const ClusterTree& rows, const ClusterTree& cols, double eta);

}  // namespace efish::hmatrix
