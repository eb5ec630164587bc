#include "efish/bem/step_solver.h"

#include <cmath>

#include "efish/core/error.h"

namespace efish::bem {

StepSolver::StepSolver(Mesh scene, SolveOptions options)
    : scene_(std::move(scene)), options_(std::move(options)) {
  if (options_.incident && scene_.Bounded()) {
    throw InputError("an incident field is only meaningful in unbounded water");
  }
  log_scale_ = options_.log_scale.value_or(scene_.elements.empty() ? 0.0 : LogScaleOf(scene_));
  const Layout layout = LayoutOf(scene_);
  // Static unknowns: everything but the scene's own constant (which belongs to the combined
  // problem's dynamic part, if it exists there).
  n_static_ = layout.constant >= 0 ? layout.size - 1 : layout.size;
  augmented_ = scene_.Bounded() && !bem_base::HasDirichlet(scene_.elements, scene_.boundaries);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n_static_, n_static_);
  b_static_ = Eigen::VectorXd::Zero(n_static_);
  const int n = scene_.size();
  if (n_static_ > 0) {
    Block blk{A, b_static_, 0, 0};
    AddElementPairs(scene_, layout, log_scale_, 0, n, 0, n, blk);
    AddGlobalEntries(scene_, layout, 0, n, 0, n, blk);
    AddIncident(scene_, layout, 0, n, options_.incident, blk);
    if (augmented_) A.array() += 1.0 / n_static_;  // + u v^T, u = v = 1/sqrt(n_S)
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(A);
    inverse_ = lu.inverse();
    if (!inverse_.allFinite()) throw InternalError("StepSolver: the scene block is singular");
  }
}

Solution StepSolver::Solve(const Mesh& robot) {
  for (const auto& b : robot.boundaries) {
    if (b.outer || b.kind != BoundaryKind::kMixed) {
      throw InputError("StepSolver: the moving body must be a mixed (electrode/skin) boundary");
    }
  }
  combined_ = scene_;
  Append(combined_, robot);
  const Layout layout = LayoutOf(combined_);
  const int nS = n_static_, N = layout.size;
  const int nd = N - nS + (augmented_ ? 1 : 0);  // dynamic unknowns (+ w)
  const int e0 = scene_.size(), e1 = combined_.size();

  B_.setZero(nS, nd);
  C_.setZero(nd, nS);
  D_.setZero(nd, nd);
  bS_ = b_static_;
  bd_.setZero(nd);
  Eigen::VectorXd bS_extra = Eigen::VectorXd::Zero(nS);
  {
    Block blk{B_.leftCols(N - nS), bS_extra, 0, nS};
    AddElementPairs(combined_, layout, log_scale_, 0, e0, e0, e1, blk);
    AddGlobalEntries(combined_, layout, 0, e0, e0, e1, blk);
  }
  bS_ += bS_extra;
  Eigen::VectorXd bd_part = Eigen::VectorXd::Zero(N - nS);
  {
    Block blk{C_.topRows(N - nS), bd_part, nS, 0};
    AddElementPairs(combined_, layout, log_scale_, e0, e1, 0, e0, blk);
    AddGlobalEntries(combined_, layout, e0, e1, 0, e0, blk);
  }
  Eigen::VectorXd bd_part2 = Eigen::VectorXd::Zero(N - nS);
  {
    Block blk{D_.topLeftCorner(N - nS, N - nS), bd_part2, nS, nS};
    AddElementPairs(combined_, layout, log_scale_, e0, e1, e0, e1, blk);
    AddGlobalEntries(combined_, layout, e0, e1, e0, e1, blk);
    AddIncident(combined_, layout, e0, e1, options_.incident, blk);
  }
  bd_.head(N - nS) = bd_part + bd_part2;
  if (augmented_) {
    // A_SS = Ahat - u v^T: the term -u w in the static rows, and the row v^T x_S - w = 0.
    const double u = 1.0 / std::sqrt(static_cast<double>(nS));
    B_.col(nd - 1).setConstant(-u);
    C_.row(nd - 1).setConstant(u);
    D_(nd - 1, nd - 1) = -1.0;
  }

  // Schur complement on the dynamic unknowns.
  Eigen::VectorXd x(N);
  if (nS > 0) {
    W_.noalias() = C_ * inverse_;
    S_ = D_;
    S_.noalias() -= W_ * B_;
    bd_.noalias() -= W_ * bS_;
  } else {
    S_ = D_;
  }
  const Eigen::VectorXd y = S_.partialPivLu().solve(bd_);
  if (nS > 0) {
    Eigen::VectorXd r = bS_;
    r.noalias() -= B_ * y;
    x.head(nS).noalias() = inverse_ * r;
  }
  x.tail(N - nS) = y.head(N - nS);
  if (!x.allFinite()) throw InternalError("StepSolver: non-finite solution");
  return Unpack(combined_, layout, x, log_scale_);
}

}  // namespace efish::bem
