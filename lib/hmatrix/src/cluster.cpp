#include "efish/hmatrix/cluster.h"

#include <algorithm>
#include <numeric>

#include "efish/core/error.h"

namespace efish::hmatrix {

namespace {

void Split(ClusterTree& t, std::span<const Vec3> points, std::span<const Box> extents, int id,
           int leaf_size) {
  const int begin = t.nodes[id].begin, end = t.nodes[id].end;
  Box box, spread;
  for (int k = begin; k < end; ++k) {
    box.Add(extents[t.order[k]]);
    spread.Add(points[t.order[k]]);
  }
  t.nodes[id].box = box;
  if (end - begin <= leaf_size) return;
  int axis = 0;
  (spread.hi - spread.lo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  // Ties broken by the element's index, so that the split does not depend on the library's
  // nth_element.
  std::nth_element(t.order.begin() + begin, t.order.begin() + mid, t.order.begin() + end,
                   [&](int a, int b) {
                     const double pa = points[a](axis), pb = points[b](axis);
                     return pa < pb || (pa == pb && a < b);
                   });
  std::sort(t.order.begin() + begin, t.order.begin() + mid);
  std::sort(t.order.begin() + mid, t.order.begin() + end);
  const int left = static_cast<int>(t.nodes.size());
  t.nodes.push_back({begin, mid, {}, -1, -1});
  t.nodes.push_back({mid, end, {}, -1, -1});
  t.nodes[id].left = left;
  t.nodes[id].right = left + 1;
  Split(t, points, extents, left, leaf_size);
  Split(t, points, extents, left + 1, leaf_size);
}

void Pair(const ClusterTree& r, const ClusterTree& c, int a, int b, double eta,
          std::vector<BlockIndex>& out) {
  const ClusterTree::Node &ra = r.nodes[a], &cb = c.nodes[b];
  const double dist = ra.box.Distance(cb.box);
  const bool admissible =
      dist > 0.0 && std::min(ra.box.Diameter(), cb.box.Diameter()) <= eta * dist;
  if (admissible || (ra.Leaf() && cb.Leaf())) {
    out.push_back({a, b, ra.begin, ra.size(), cb.begin, cb.size(), admissible});
    return;
  }
  if (ra.Leaf()) {
    Pair(r, c, a, cb.left, eta, out);
    Pair(r, c, a, cb.right, eta, out);
  } else if (cb.Leaf()) {
    Pair(r, c, ra.left, b, eta, out);
    Pair(r, c, ra.right, b, eta, out);
  } else {
    for (int x : {ra.left, ra.right})
      for (int y : {cb.left, cb.right}) Pair(r, c, x, y, eta, out);
  }
}

}  // namespace

ClusterTree ClusterTree::Build(std::span<const Vec3> points, std::span<const Box> extents,
                               int leaf_size) {
  if (points.size() != extents.size()) throw InternalError("ClusterTree: points != extents");
  if (leaf_size < 1) throw InputError("hmatrix: leaf_size must be at least 1");
  ClusterTree t;
  const int n = static_cast<int>(points.size());
  t.order.resize(n);
  std::iota(t.order.begin(), t.order.end(), 0);
  if (n > 0) {
    t.nodes.push_back({0, n, {}, -1, -1});
    Split(t, points, extents, 0, leaf_size);
  }
  t.position.assign(n, 0);
  for (int k = 0; k < n; ++k) t.position[t.order[k]] = k;
  return t;
}

std::vector<BlockIndex> Partition(const ClusterTree& rows, const ClusterTree& cols, double eta) {
  if (!(eta > 0.0)) throw InputError("hmatrix: admissibility eta must be positive");
  std::vector<BlockIndex> out;
  if (!rows.nodes.empty() && !cols.nodes.empty()) Pair(rows, cols, 0, 0, eta, out);
  return out;
}

}  // namespace efish::hmatrix
