// The 3-D Laplace layer potentials of a flat triangle in closed form (docs/bem3d.md):
//   single layer  S(x) = integral over T of G(x, y) dA_y,          G = 1 / (4 pi |x - y|),
//   double layer  D(x) = integral over T of dG/dn_y (x, y) dA_y   (n the triangle's normal),
// for any x, on or off the triangle's plane. D is the signed solid angle of T seen from x over
// 4 pi (van Oosterom and Strackee's formula), S the edge sum of logarithms minus the height times
// that solid angle (the classic result of Wilton et al. and Graglia). On the triangle's plane
// D = 0 and S is finite, so the self terms are exact.
#pragma once

#include <array>

#include <Eigen/Geometry>

#include "efish/core/types.h"

namespace efish::bem3d {

struct Layers {
  double single = 0.0;  ///< S [m] (the integral of 1 / (4 pi r): a length)
  double dbl = 0.0;     ///< D [-]
};

/// Both layers of the triangle p0 p1 p2 (normal (p1 - p0) x (p2 - p0), normalised) at x.
Layers TriangleLayers(const Vec3& x, const std::array<Vec3, 3>& p);
/// TriangleLayers(x, p).dbl alone (the same bits), without the single layer's logarithms.
double TriangleDoubleLayer(const Vec3& x, const std::array<Vec3, 3>& p);

/// Gauss-Legendre quadrature (n x n points on the collapsed square of each sub-triangle) over a
/// subdivision of the triangle into 4^levels: the slow, obviously correct reference the closed
/// forms are tested against, for points off the triangle.
Layers TriangleLayersByQuadrature(const Vec3& x, const std::array<Vec3, 3>& p, int n, int levels);

}  // namespace efish::bem3d
