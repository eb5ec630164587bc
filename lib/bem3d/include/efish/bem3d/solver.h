// The 3-D Laplace BEM with piecewise-constant densities on flat triangles and centroid
// collocation (docs/bem3d.md), the 3-D counterpart of efish/bem/solver.h:
//   1/2 phi_l + sum_m H_lm phi_m - sum_m G_lm q_m [- C] = phi_inc(x_l),
// G_lm and H_lm the single and double layers of triangle m at the centroid of l (closed forms,
// efish/bem3d/kernels.h). Boundary kinds as in 2-D: Dirichlet / Neumann triangles, floating
// perfect conductors (one unknown potential, zero net current), finite-conductivity bodies (a
// second BIE inside), a closed tank or unbounded water. Currents come out in amperes.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "efish/bem3d/mesh.h"
#include "efish/bem_base/layout.h"

namespace efish::bem3d {

/// An applied potential, harmonic everywhere (unbounded water only).
using IncidentField = std::function<double(const Vec3&)>;

/// Unbounded water: what holds at infinity.
enum class Infinity {
  kZeroCurrent,  ///< the potential there is unknown and the currents sum to zero (an isolated
                 ///< robot; the 2-D model's only choice)
  kGrounded,     ///< the potential there is 0 and current may flow to infinity (one electrode)
};

struct SolveOptions {
  IncidentField incident;
  Infinity infinity = Infinity::kZeroCurrent;
  /// A closed tank with Dirichlet data: enforce the zero total current exactly with an unknown
  /// constant C in every equation (it tends to 0 with the mesh; the exact solution conserves).
  /// Without it the collocation conserves current only to the discretisation error.
  bool conserve = true;
};

/// The unknowns, numbered as in 2-D (efish/bem_base/layout.h): per triangle its primary unknown
/// (q on Dirichlet and floating triangles, phi elsewhere) then, on transmission bodies, its
/// flux; per floating boundary its potential; then the constant C (the gauge of a closed tank
/// without Dirichlet data; with Dirichlet data, the potential at infinity with
/// Infinity::kZeroCurrent, or in a tank the shift of `conserve`).
using Layout = bem_base::Layout;
Layout LayoutOf(const Mesh& mesh, const SolveOptions& options);

struct Solution {
  Eigen::VectorXd phi;  ///< per triangle [V]
  Eigen::VectorXd q;    ///< dphi/dn per triangle (water side, n out of the water) [V/m]
  std::vector<double> floating_potential;  ///< per boundary (NaN unless floating)
  double constant = 0.0;                   ///< C
};

/// A view of the system: rows [row0, row0 + A.rows()) and columns [col0, col0 + A.cols()) of
/// the global matrix, b the right-hand side of those rows. Entries outside are skipped.
struct Block {
  Eigen::Ref<Eigen::MatrixXd> A;
  Eigen::Ref<Eigen::VectorXd> b;
  int row0, col0;
};

/// The pair contributions of rows l in [l0, l1) (their BIEs, and the inside BIEs of
/// transmission triangles) from columns m in [m0, m1) (unknowns, or the right-hand side for known
/// data); the incident field goes into the rows' right-hand side when m0 == 0. Rows in parallel.
void AddElementPairs(const Mesh& mesh, const Layout& layout, const std::vector<Facet>& facets,
                     const SolveOptions& options, int l0, int l1, int m0, int m1, Block& block);
/// The entries that are not pairs: C's column in the rows of [l0, l1), the floating rows and
/// C's row in the columns of [m0, m1).
void AddGlobalEntries(const Mesh& mesh, const Layout& layout, const std::vector<Facet>& facets,
                      int l0, int l1, int m0, int m1, Block& block);
std::vector<Facet> FacetsOf(const Mesh& mesh);
/// The boundary data from the solution vector.
Solution Unpack(const Mesh& mesh, const Layout& layout, const Eigen::VectorXd& x);

/// Assembles (in parallel) and solves by dense LU: the reference path.
Solution SolveDense(const Mesh& mesh, const SolveOptions& options = {});

/// Current into each electrode I_i = -gamma sum_{m in e_i} q_m A_m [A].
std::vector<double> ElectrodeCurrents(const Mesh& mesh, const Solution& s, double conductivity);
/// -gamma sum over all triangles of q_m A_m [A]: zero for exact conservation in a closed tank.
double ConservationResidual(const Mesh& mesh, const Solution& s, double conductivity);
/// The current through boundary b (into the body) [A].
double BoundaryCurrent(const Mesh& mesh, const Solution& s, double conductivity, int b);

/// The potential at a point of the water (not on the surface).
double PotentialInWater(const Mesh& mesh, const Solution& s, const Vec3& x,
                        const SolveOptions& options = {});

}  // namespace efish::bem3d
