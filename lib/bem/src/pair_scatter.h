// How the kernel integrals of element m, seen from one collocation row, enter that row of the
// system: which unknown's column gets G or H, and what goes to the right-hand side for known
// data. Shared by the dense assembly (scalars) and the fast step's expansions (coefficient
// vectors, one per expansion term), so that the two cannot disagree on a sign.
#pragma once

#include "efish/bem/mesh.h"
#include "efish/bem/solver.h"

namespace efish::bem {

/// `add(column, value)` and `rhs(value)` receive -G, H, G * data and -H * data (T: a double or an
/// Eigen vector). The jump term and a transmission body's inside row are the caller's.
template <class T, class AddFn, class RhsFn>
void ScatterPair(const Mesh& mesh, const Layout& layout, int m, const T& G, const T& H, AddFn&& add,
                 RhsFn&& rhs) {
  const Element& em = mesh.elements[m];
  const Boundary& bm = mesh.boundaries[em.boundary];
  switch (bm.kind) {
    case BoundaryKind::kMixed:
      if (em.bc.type == Bc::kDirichlet) {
        add(layout.primary[m], -G);
        rhs(-H * em.bc.value);
      } else {
        add(layout.primary[m], H);
        rhs(G * em.bc.value);
      }
      break;
    case BoundaryKind::kFloating:
      add(layout.primary[m], -G);
      add(layout.floating[em.boundary], H);
      break;
    case BoundaryKind::kTransmission:
      add(layout.primary[m], H);
      add(layout.transmission[m], -G);
      break;
  }
}

}  // namespace efish::bem
