// The 2-D Laplace BEM with constant elements and midpoint collocation (docs/physics.md section 2):
//   1/2 phi_l + sum_m H_lm phi_m - sum_m G_lm q_m [- C] = phi_inc(x_l)
// with Dirichlet / Neumann elements, floating perfect conductors, finite-conductivity bodies
// (a second BIE inside), and bounded (tank) or unbounded water.
//
// Degenerate scale: the log kernel is taken as ln(ell / r) with ell = the mesh diameter, which
// keeps the boundary's logarithmic capacity below ell/2 (never 1) and makes the discrete
// problem exactly independent of the length unit. Unbounded water adds the unknown potential at
// infinity C with the zero-total-current condition; a problem with no Dirichlet data (defined
// only up to a constant) adds C with a zero-mean gauge on its first boundary.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "efish/bem/mesh.h"
#include "efish/bem_base/layout.h"

namespace efish::bem {

/// An incident (applied) potential, harmonic everywhere: phi = phi_inc + scattered part.
/// Used for the unbounded uniform-field references; null = none.
using IncidentField = std::function<double(const Vec2&)>;

/// The unknown layout of a mesh's linear system (rows and columns share the numbering).
/// The numbering of the unknowns (efish/bem_base/layout.h).
using Layout = bem_base::Layout;
/// The layout of `mesh`: C is the gauge of a tank without Dirichlet data, or the potential at
/// infinity (with the zero-total-current row) of unbounded water with Dirichlet data.
Layout LayoutOf(const Mesh& mesh);

/// The solved boundary data.
struct Solution {
  Eigen::VectorXd phi;  ///< potential on each element [V]
  Eigen::VectorXd q;    ///< dphi/dn on each element (water side, n out of the water) [V/m]
  std::vector<double> floating_potential;  ///< per boundary (NaN unless floating) [V]
  double constant = 0.0;   ///< C: the potential at infinity (unbounded) or the gauge shift
  double log_scale = 0.0;  ///< ln(ell) of the kernel used
};

struct SolveOptions {
  IncidentField incident;  ///< only for unbounded water
  /// ln(ell) of the kernel; unset = ln(mesh diameter). The step solver fixes it for a scene so
  /// that every step (and the dense reference it is checked against) uses the same kernel.
  std::optional<double> log_scale;
};

/// Assembles the full system and solves it by dense LU (the reference path).
Solution SolveDense(const Mesh& mesh, const SolveOptions& options = {});

/// Electrode currents I_i = - gamma eta sum_{m in e_i} q_m L_m [A] (current INTO electrode i).
std::vector<double> ElectrodeCurrents(const Mesh& mesh, const Solution& s, double conductivity,
                                      double eta);

/// sum over ALL elements of q_m L_m times -gamma eta [A]: zero for exact conservation.
double ConservationResidual(const Mesh& mesh, const Solution& s, double conductivity, double eta);

/// Potential and electric field at a point: in the water, or inside a transmission body.
/// Returns NaN inside an insulating / conducting body or outside the tank.
struct FieldSample {
  double phi;  ///< [V]
  Vec2 e;      ///< E = -grad phi [V/m]
};
FieldSample EvaluateField(const Mesh& mesh, const Solution& s, const Vec2& x,
                          const SolveOptions& options = {});

// ---- building blocks shared by the dense and the step solvers -------------------------------

/// ln(ell) used for a mesh (ell = its diameter).
double LogScaleOf(const Mesh& mesh);

/// A view of the system matrix: the rows [row0, row0 + A.rows()) and columns
/// [col0, col0 + A.cols()) of the global system; b is the right-hand side of those rows.
/// A row (column) map, when given, replaces the offset: global index -> local index, or -1 for
/// an index outside the block (it covers every global index). It gathers scattered rows or
/// columns (the scene elements near the robot) into a compact block.
struct Block {
  Eigen::Ref<Eigen::MatrixXd> A;
  Eigen::Ref<Eigen::VectorXd> b;
  int row0, col0;
  const int* row_map = nullptr;
  const int* col_map = nullptr;
  bool transposed = false;  ///< A holds the block's transpose: entry (r, c) is A(c, r)
};

/// Which kernel code fills the matrix: the fast row-wise path (default) or the per-pair
/// closed forms of kernels.h (the slow, obviously correct reference it is tested against).
/// kAngleSeries: the row-wise path with each element's subtended angle from atan2(cross, dot),
/// by its odd series when |cross/dot| < 1/8 (most pairs): the fast step's kernels (same values
/// to round-off; the dense and reuse paths keep kFast so that their results do not move).
enum class KernelPath { kFast, kReference, kAngleSeries };

/// G and H (without the 1/2 jump) of the elements [m0, m1) seen from the midpoint of element l.
void KernelRow(const Mesh& mesh, int l, int m0, int m1, double log_scale, double* G, double* H,
               KernelPath path = KernelPath::kFast);

/// Adds the contributions of the element pairs (l, m), l in [l0, l1) (rows: the BIE at x_l and
/// the inside BIE if l is on a transmission body), m in [m0, m1) (columns of m's unknowns, or the
/// right-hand side for its known data) to the block. Entries outside the block are skipped.
/// Rows are filled in parallel (OpenMP) when built with it.
void AddElementPairs(const Mesh& mesh, const Layout& layout, double log_scale, int l0, int l1,
                     int m0, int m1, Block& block, KernelPath path = KernelPath::kFast);

/// The same from kernel values computed elsewhere (KernelRow's, without the jump): pair (l, m)
/// reads G[(l - l0) * stride + m - m0] and H likewise. Serial: a caller filling rows in
/// parallel calls it per row (rows do not share entries).
void AddKernelPairs(const Mesh& mesh, const Layout& layout, int l0, int l1, int m0, int m1,
                    const double* G, const double* H, std::ptrdiff_t stride, Block& block);

/// Adds the entries that do not come from element pairs: C's column in the rows of elements
/// [l0, l1), and the entries of the C row and the floating rows in the columns of elements
/// [m0, m1) (with their right-hand side).
void AddGlobalEntries(const Mesh& mesh, const Layout& layout, int l0, int l1, int m0, int m1,
                      Block& block);

/// Adds the incident potential to the right-hand side of the rows of elements [l0, l1).
void AddIncident(const Mesh& mesh, const Layout& layout, int l0, int l1,
                 const IncidentField& incident, Block& block);

/// Reads the solution vector back into boundary data.
Solution Unpack(const Mesh& mesh, const Layout& layout, const Eigen::VectorXd& x, double log_scale);

}  // namespace efish::bem
