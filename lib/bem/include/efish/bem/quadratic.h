// Higher-order reference solver: continuous quadratic elements on exact circles (isoparametric
// in the angle, so the geometry is exact), nodal collocation, the log singularity integrated
// analytically (polynomial x ln|xi - xi0| moments) and the rest by Gauss-Legendre with
// distance-driven subdivision. Same boundary conditions and formulation as the constant-element
// solver (solver.h); used for convergence studies (expected O(h^3) or better).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "efish/bem/mesh.h"
#include "efish/bem/solver.h"

namespace efish::bem::quadratic {

struct Circle {
  std::string name;
  Vec2 center = Vec2::Zero();
  double radius = 1.0;
  int elements = 16;   ///< quadratic elements (2 * elements nodes)
  bool outer = false;  ///< the tank (water inside)
  BoundaryKind kind = BoundaryKind::kMixed;
  double conductivity_ratio = 1.0;
  /// Condition at a point of the circle (kMixed): Dirichlet phi or Neumann dphi/dn (n out of
  /// the water), with an electrode id.
  std::function<ElementBc(const Vec2&)> bc = [](const Vec2&) { return ElementBc{}; };
};

struct Node {
  Vec2 x;
  int circle;
  ElementBc bc;
  double weight;  ///< integral of the node's shape function over the circle [m]
};

struct Result {
  std::vector<Node> nodes;
  Eigen::VectorXd phi, q;  ///< nodal values (q = dphi/dn, n out of the water)
  std::vector<double> floating_potential;
  double constant = 0.0;

  /// Current into electrode `id`: - gamma eta sum w q.
  double Current(int id, double conductivity, double eta) const;
};

/// Solves the problem on the circles (bounded if one is `outer`).
Result Solve(const std::vector<Circle>& circles, const IncidentField& incident = {});

}  // namespace efish::bem::quadratic
