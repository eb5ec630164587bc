// Flexible, restarted GMRES (docs/bem.md "Later steps on an earlier step's factors", docs/bem3d.md
// "The compressed solve"): the one implementation of both BEMs' iterative solves.
//
// Right preconditioning with the preconditioned vectors kept (z_k = M^-1 v_k, y += Z c), so that
// M^-1 need not be the same linear map at every iteration (a single-precision one is not, to its
// round-off); modified Gram-Schmidt Arnoldi and Givens rotations. A cycle's final residual is
// formed from the Arnoldi relation A Z = V Hbar (r0 - V Hbar c, Hbar the Hessenberg matrix before
// its rotations): the products A z_k are the ones the iterations made, so the check needs no
// further product by A, and it does not trust the rotated recurrence's |g_k| nor the
// orthogonality of V.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace efish {

struct GmresResult {
  int iterations = 0;     ///< products by A over all cycles
  int cycles = 0;         ///< restarts + 1
  double residual = 0.0;  ///< |b - A y| / |b| at the end (from the last cycle's Arnoldi relation)
  bool converged = false;
  double initial_residual = 0.0;  ///< |b - A y0| / |b| of the guess y0
};

/// One GMRES cycle of at most `max_it` iterations for A y = b from the guess y (updated in
/// place). `apply(x, w)` sets w = A x; `precondition(v)` replaces v by M^-1 v. Converged when
/// |b - A y| <= tol |b|.
template <class Apply, class Precondition>
GmresResult GmresCycle(const Apply& apply, const Precondition& precondition,
                       const Eigen::VectorXd& b, double tol, int max_it, Eigen::VectorXd& y) {
  const int n = static_cast<int>(b.size());
  const double bnorm = b.norm();
  GmresResult result;
  result.cycles = 1;
  Eigen::MatrixXd V(n, max_it + 1), Z(n, max_it), H = Eigen::MatrixXd::Zero(max_it + 1, max_it);
  Eigen::MatrixXd Hbar = Eigen::MatrixXd::Zero(max_it + 1, max_it);  // H before the rotations
  Eigen::VectorXd cs(max_it), sn(max_it), g = Eigen::VectorXd::Zero(max_it + 1);
  Eigen::VectorXd z(n), w(n);
  apply(y, w);
  const Eigen::VectorXd r0 = b - w;
  const double r0norm = r0.norm();
  result.initial_residual = bnorm > 0.0 ? r0norm / bnorm : 0.0;
  if (r0norm <= tol * bnorm) {
    result.residual = bnorm > 0.0 ? r0norm / bnorm : 0.0;
    result.converged = true;
    return result;
  }
  V.col(0) = r0 / r0norm;
  g(0) = r0norm;
  int k = 0;
  while (k < max_it) {
    z = V.col(k);
    precondition(z);
    Z.col(k) = z;
    apply(z, w);
    for (int i = 0; i <= k; ++i) {
      H(i, k) = V.col(i).dot(w);
      w.noalias() -= H(i, k) * V.col(i);
    }
    H(k + 1, k) = w.norm();
    Hbar.col(k).head(k + 2) = H.col(k).head(k + 2);
    const bool breakdown = H(k + 1, k) == 0.0;  // the Krylov space holds the solution
    if (breakdown) {
      V.col(k + 1).setZero();
    } else {
      V.col(k + 1) = w / H(k + 1, k);
    }
    for (int i = 0; i < k; ++i) {
      const double t = cs(i) * H(i, k) + sn(i) * H(i + 1, k);
      H(i + 1, k) = -sn(i) * H(i, k) + cs(i) * H(i + 1, k);
      H(i, k) = t;
    }
    const double r = std::hypot(H(k, k), H(k + 1, k));
    if (r == 0.0) break;
    cs(k) = H(k, k) / r;
    sn(k) = H(k + 1, k) / r;
    H(k, k) = r;
    H(k + 1, k) = 0.0;
    g(k + 1) = -sn(k) * g(k);
    g(k) = cs(k) * g(k);
    ++k;
    if (std::abs(g(k)) <= tol * bnorm || breakdown) break;
  }
  result.iterations = k;
  if (k == 0) {
    result.residual = r0norm / bnorm;
    return result;
  }
  const Eigen::VectorXd c = H.topLeftCorner(k, k).triangularView<Eigen::Upper>().solve(g.head(k));
  y.noalias() += Z.leftCols(k) * c;
  const Eigen::VectorXd hc = Hbar.topLeftCorner(k + 1, k) * c;
  const Eigen::VectorXd r = r0 - V.leftCols(k + 1) * hc;
  const double rnorm = r.norm();
  result.residual = rnorm / bnorm;
  result.converged = rnorm <= tol * bnorm && y.allFinite();
  return result;
}

/// Restarted GMRES: cycles of at most `restart` iterations until |b - A y| <= tol |b| or
/// `max_it` iterations in all. A cycle that makes no progress (breakdown without convergence)
/// ends the solve unconverged.
template <class Apply, class Precondition>
GmresResult Gmres(const Apply& apply, const Precondition& precondition, const Eigen::VectorXd& b,
                  double tol, int restart, int max_it, Eigen::VectorXd& y) {
  GmresResult total;
  while (total.iterations < max_it) {
    const int it = std::min(restart, max_it - total.iterations);
    const GmresResult cycle = GmresCycle(apply, precondition, b, tol, it, y);
    total.iterations += cycle.iterations;
    total.cycles += 1;
    total.residual = cycle.residual;
    total.converged = cycle.converged;
    if (total.cycles == 1) total.initial_residual = cycle.initial_residual;
    if (cycle.converged || cycle.iterations == 0 || !y.allFinite()) break;
  }
  return total;
}

}  // namespace efish
