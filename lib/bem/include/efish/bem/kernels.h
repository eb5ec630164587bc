// Closed-form integrals of the 2-D Laplace kernels over a straight element [a, b]
// (docs/physics.md section 2). G(x, y) = (1/2pi) ln(ell / r), r = |y - x|, with a length scale ell
// (ell = 1 gives the textbook kernel; efish uses the mesh diameter so that the kernel is immune to
// the degenerate scale and independent of the length unit). n is the right normal of a -> b.
#pragma once

#include "efish/core/types.h"

namespace efish::bem {

/// Integrals over the element of the single layer G and double layer H = dG/dn_y for a unit
/// density, seen from the point x.
struct Layers {
  double single;  ///< int (1/2pi) ln(ell/r) dl                     [m]
  double dbl;     ///< int d/dn_y (1/2pi) ln(ell/r) dl  (= -angle/2pi) [-]
};

/// x anywhere (on the element too). `self` = x is the element's own midpoint (H = 0 then).
Layers StraightLayers(const Vec2& x, const Vec2& a, const Vec2& b, double log_scale, bool self);

/// Gradients with respect to x of the two integrals above (for E = -grad phi), x off the element.
struct LayerGradients {
  Vec2 single;
  Vec2 dbl;
};
LayerGradients StraightLayerGradients(const Vec2& x, const Vec2& a, const Vec2& b);

/// Signed angle subtended at x by the element, counter-clockwise from (a - x) to (b - x).
inline double SubtendedAngle(const Vec2& x, const Vec2& a, const Vec2& b) {
  const Vec2 ra = a - x, rb = b - x;
  return std::atan2(Cross2(ra, rb), ra.dot(rb));
}

}  // namespace efish::bem
