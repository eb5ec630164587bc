#include "efish/bem3d/step_solver.h"

#include <cmath>

#include "efish/core/error.h"

namespace efish::bem3d {

namespace {
// The unknowns of the scene's boundaries come first in any combined layout (Layout numbers
// boundary by boundary, the globals last), so their count is the static block's size.
int StaticUnknowns(const Mesh& scene, const Layout& L) {
  int n = 0;
  for (int m = 0; m < scene.size(); ++m) n += 1 + (L.transmission[m] >= 0 ? 1 : 0);
  for (std::size_t b = 0; b < scene.boundaries.size(); ++b) n += L.floating[b] >= 0 ? 1 : 0;
  return n;
}
}  // namespace

StepSolver::StepSolver(Mesh scene, SolveOptions options)
    : scene_(std::move(scene)), options_(std::move(options)) {
  scene_facets_ = FacetsOf(scene_);
  if (scene_.size() == 0) return;
  const Layout L = LayoutOf(scene_, options_);
  n_static_ = StaticUnknowns(scene_, L);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n_static_, n_static_);
  b_static_ = Eigen::VectorXd::Zero(n_static_);
  Block block{A, b_static_, 0, 0};
  AddElementPairs(scene_, L, scene_facets_, options_, 0, scene_.size(), 0, scene_.size(), block);
  AddGlobalEntries(scene_, L, scene_facets_, 0, scene_.size(), 0, scene_.size(), block);
  A.array() += 1.0 / n_static_;  // + u v^T with u = v = 1 / sqrt(n)
  lu_.compute(A);
  Minv_u_ = lu_.solve(Eigen::VectorXd::Constant(n_static_, 1.0 / std::sqrt(n_static_)));
}

Solution StepSolver::Solve(const Mesh& robot) {
  combined_ = scene_;
  Append(combined_, robot);
  if (n_static_ == 0) return SolveDense(combined_, options_);
  const Layout L = LayoutOf(combined_, options_);
  const int nS = n_static_, nD = L.size - n_static_, n = combined_.size(), s0 = scene_.size();
  std::vector<Facet> facets = scene_facets_;
  for (int m = s0; m < n; ++m) facets.push_back(combined_.FacetOf(m));
  // The blocks that involve the robot: the static rows over the dynamic columns (with the
  // robot's known data in their right-hand side), and the dynamic rows over all columns (their
  // right-hand side from every triangle's known data, the incident field and C's row).
  Eigen::MatrixXd A_SD = Eigen::MatrixXd::Zero(nS, nD), A_D = Eigen::MatrixXd::Zero(nD, L.size);
  Eigen::VectorXd b_S = b_static_, b_D = Eigen::VectorXd::Zero(nD);
  Block sd{A_SD, b_S, 0, nS};
  AddElementPairs(combined_, L, facets, options_, 0, s0, s0, n, sd);
  AddGlobalEntries(combined_, L, facets, 0, s0, s0, n, sd);  // C's column in the scene's rows
  Block d{A_D, b_D, nS, 0};
  AddElementPairs(combined_, L, facets, options_, s0, n, 0, n, d);
  AddGlobalEntries(combined_, L, facets, s0, n, 0, n, d);
  const auto A_DS = A_D.leftCols(nS);
  const auto A_DD = A_D.rightCols(nD);
  // Bordered Schur complement: x_S = M^-1 (b_S - A_SD x_D + u w), w = v^T x_S.
  const double u = 1.0 / std::sqrt(nS);
  const Eigen::MatrixXd W = lu_.solve(A_SD);  // M^-1 A_SD
  const Eigen::VectorXd y = lu_.solve(b_S);   // M^-1 b_S
  Eigen::MatrixXd K(nD + 1, nD + 1);
  Eigen::VectorXd r(nD + 1);
  K.topLeftCorner(nD, nD) = A_DD - A_DS * W;
  K.topRightCorner(nD, 1) = A_DS * Minv_u_;
  K.bottomLeftCorner(1, nD) = u * W.colwise().sum();
  K(nD, nD) = 1.0 - u * Minv_u_.sum();
  r.head(nD) = b_D - A_DS * y;
  r(nD) = u * y.sum();
  const Eigen::VectorXd z = K.partialPivLu().solve(r);
  Eigen::VectorXd x(L.size);
  x.tail(nD) = z.head(nD);
  x.head(nS) = y - W * z.head(nD) + Minv_u_ * z(nD);
  return Unpack(combined_, L, x);
}

}  // namespace efish::bem3d
