// The 3-D system's entries, written once for every path that forms them (the dense assembly,
// the compressed solve's preconditioner): add(row, col, v) for an unknown's coefficient,
// rhs(row, v) for known data (docs/bem3d.md "Formulation").
#pragma once

#include "efish/bem3d/solver.h"

namespace efish::bem3d {

/// The contributions of column triangle m to the rows of triangle l, given the layers G (single)
/// and Hk (double, 0 on the diagonal) of m at l's centroid and the jump (1/2 when l == m).
template <class Add, class Rhs>
inline void PairEntries(const Mesh& mesh, const Layout& L, int l, int m, double G, double Hk,
                        double jump, const Add& add, const Rhs& rhs) {
  const int row = L.primary[l], row_in = L.transmission[l];
  const Triangle& tm = mesh.triangles[m];
  const Boundary& bm = mesh.boundaries[tm.boundary];
  const double H = Hk + jump;
  switch (bm.kind) {
    case BoundaryKind::kMixed:
      if (tm.bc.type == Bc::kDirichlet) {
        add(row, L.primary[m], -G);
        rhs(row, -H * tm.bc.value);
      } else {
        add(row, L.primary[m], H);
        rhs(row, G * tm.bc.value);
      }
      break;
    case BoundaryKind::kFloating:
      add(row, L.primary[m], -G);
      add(row, L.floating[tm.boundary], H);
      break;
    case BoundaryKind::kTransmission:
      add(row, L.primary[m], H);
      add(row, L.transmission[m], -G);
      if (row_in >= 0 && mesh.triangles[l].boundary == tm.boundary) {
        // Inside: 1/2 phi - sum H phi + (gamma / gamma_in) sum G q = 0.
        add(row_in, L.primary[m], jump - Hk);
        add(row_in, L.transmission[m], G / bm.conductivity_ratio);
      }
      break;
  }
}

/// The entries that are not pairs: C's column in the rows of [l0, l1), the floating rows and
/// C's row in the columns of [m0, m1).
template <class Add, class Rhs>
inline void GlobalEntries(const Mesh& mesh, const Layout& L, const std::vector<Facet>& facets,
                          int l0, int l1, int m0, int m1, const Add& add, const Rhs& rhs) {
  const int c = L.constant;
  if (c >= 0)
    for (int l = l0; l < l1; ++l) add(L.primary[l], c, -1.0);
  // The rows that are not BIEs: zero net current of each floating body, and C's row.
  const int outer = bem_base::OuterBoundary(mesh.boundaries);
  for (int m = m0; m < m1; ++m) {
    const Triangle& tm = mesh.triangles[m];
    const Boundary& bm = mesh.boundaries[tm.boundary];
    const double area = facets[m].area;
    if (bm.kind == BoundaryKind::kFloating) add(L.floating[tm.boundary], L.primary[m], area);
    if (c < 0) continue;
    if (L.gauge) {
      if (tm.boundary == outer) add(c, L.primary[m], area);  // mean phi on the tank = 0
      continue;
    }
    switch (bm.kind) {  // zero total current
      case BoundaryKind::kMixed:
        if (tm.bc.type == Bc::kDirichlet) {
          add(c, L.primary[m], area);
        } else {
          rhs(c, -area * tm.bc.value);
        }
        break;
      case BoundaryKind::kFloating:
        add(c, L.primary[m], area);
        break;
      case BoundaryKind::kTransmission:
        add(c, L.transmission[m], area);
        break;
    }
  }
}

}  // namespace efish::bem3d
