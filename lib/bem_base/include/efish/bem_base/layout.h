// The numbering of a BEM system's unknowns, the same in 2-D and 3-D (docs/bem.md, docs/bem3d.md
// "Formulation"). A mesh is a list of elements (each with `boundary` and `bc`) and a list of
// boundaries (each with `kind`, `outer`, `first` and `count`, its elements' range).
#pragma once

#include <cstddef>
#include <vector>

#include "efish/bem_base/boundary.h"

namespace efish::bem_base {

/// Per element: one primary unknown (q for Dirichlet and floating elements, phi otherwise);
/// per transmission element: its flux q as a second unknown (and the inside BIE as a row);
/// per floating boundary: its potential (and the zero-current row); optionally the constant C.
/// Unknowns are numbered element by element in mesh order (each element's primary, then its
/// transmission flux), then the floating potentials, then C, so a mesh whose static boundaries
/// come first has its static unknowns first.
struct Layout {
  std::vector<int> primary;       ///< per element
  std::vector<int> transmission;  ///< per element, -1 unless on a transmission boundary
  std::vector<int> floating;      ///< per boundary, -1 unless floating
  int constant = -1;              ///< C (potential at infinity or gauge), -1 if absent
  bool gauge = false;             ///< C's row is the zero-mean gauge, else the zero-current row
  int size = 0;
};

/// When a layout with Dirichlet data carries the constant C with the zero-total-current row (a
/// mesh without Dirichlet data in a tank always carries C as its gauge).
struct ConstantRule {
  bool bounded = false;   ///< in a tank (C then shifts every potential)
  bool unbounded = true;  ///< in unbounded water (C: the potential at infinity)
};

/// The index of the outer (tank) boundary, -1 in unbounded water.
template <class Boundary>
int OuterBoundary(const std::vector<Boundary>& boundaries) {
  for (std::size_t i = 0; i < boundaries.size(); ++i)
    if (boundaries[i].outer) return static_cast<int>(i);
  return -1;
}

/// True when an element of a mixed boundary has a Dirichlet condition.
template <class Element, class Boundary>
bool HasDirichlet(const std::vector<Element>& elements, const std::vector<Boundary>& boundaries) {
  for (const Element& e : elements)
    if (boundaries[e.boundary].kind == BoundaryKind::kMixed && e.bc.type == Bc::kDirichlet)
      return true;
  return false;
}

template <class Element, class Boundary>
Layout LayoutOf(const std::vector<Element>& elements, const std::vector<Boundary>& boundaries,
                ConstantRule rule) {
  Layout L;
  L.primary.assign(elements.size(), -1);
  L.transmission.assign(elements.size(), -1);
  L.floating.assign(boundaries.size(), -1);
  int idx = 0;
  for (std::size_t bi = 0; bi < boundaries.size(); ++bi) {
    const Boundary& b = boundaries[bi];
    for (int m = b.first; m < b.first + b.count; ++m) {
      L.primary[m] = idx++;
      if (b.kind == BoundaryKind::kTransmission) L.transmission[m] = idx++;
    }
    if (b.kind == BoundaryKind::kFloating) L.floating[bi] = idx++;
  }
  const bool dirichlet = HasDirichlet(elements, boundaries);
  if (OuterBoundary(boundaries) >= 0) {
    if (!dirichlet) {  // defined up to a constant: gauge it
      L.constant = idx++;
      L.gauge = true;
    } else if (rule.bounded) {
      L.constant = idx++;
    }
  } else if (dirichlet && rule.unbounded) {
    L.constant = idx++;
  }
  L.size = idx;
  return L;
}

}  // namespace efish::bem_base
