// The boundary conditions of an element and the kinds of closed boundary, the same for the 2-D
// segments (efish/bem/mesh.h) and the 3-D triangles (efish/bem3d/mesh.h); docs/bem.md.
#pragma once

namespace efish::bem_base {

enum class Bc { kDirichlet, kNeumann };

/// Boundary condition of one element: phi = value (Dirichlet) or dphi/dn = value (Neumann).
struct ElementBc {
  Bc type = Bc::kNeumann;
  double value = 0.0;  ///< [V] or [V/m]
  int electrode = -1;  ///< electrode id (>= 0) whose current this element carries
};

/// How a closed boundary behaves as a whole.
enum class BoundaryKind {
  kMixed,         ///< per-element Dirichlet / Neumann conditions (walls, skin, electrodes)
  kFloating,      ///< perfect conductor: unknown constant potential, zero net current
  kTransmission,  ///< finite conductivity: a second domain inside, coupled by continuity
};

}  // namespace efish::bem_base
