// The fast step's expansions (docs/bem.md, "The fast step"), in complex coordinates z = x + iy,
// for a straight element [a, b] with unit tangent tau = (b - a) / L and a centre c; rho scales
// the coordinates so that every power stays bounded: W = (w - c) / rho.
//
// Robot element (|W| <= 1) seen from a far scene point z (zeta = rho / (z - c), |zeta| <= ratio):
//   G = (1/2pi) [L ln(ell) - L ln|z - c| + Re sum_{j=1..p} alpha_j zeta^j],
//   H = (1/2pi) Im sum_{j=1..p} beta_j zeta^j,
//   nu_k = (B^(k+1) - A^(k+1)) / (k + 1),  alpha_j = rho conj(tau) nu_j / j,  beta_j = nu_(j-1).
// Far scene element (|W| >= 1 / ratio) seen from a robot point z (xi = (z - c) / rho, |xi| <= 1):
//   G = G(c) + (1/2pi) Re sum_{k=1..p} alpha'_k xi^k,   H = -(1/2pi) Im sum_{k=0..p} kappa_k xi^k,
//   kappa_0 = ln(B / A), kappa_k = (A^-k - B^-k) / k,  alpha'_k = rho conj(tau) kappa_(k-1) / k.
// Real bases: [1, ln|z - c|, Re zeta, Im zeta, ...] (scene rows), [1, Re xi, Im xi, ...] (robot
// rows); coefficient vectors of G and H on them enter the system through ScatterPair, the same
// rule as the exact entries.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <complex>

#include "efish/bem/solver.h"

namespace efish::bem::detail {

using cd = std::complex<double>;
inline constexpr double kInv2Pi = 0.5 / kPi;
// The exact blocks' kernels are KernelRow(KernelPath::kAngleSeries)'s, computed on element
// tables (SeriesRow, element_table.h): the same numbers, fewer operations per pair.

inline cd Z(const Vec2& v) {
  return {v.x(), v.y()};
}

inline double SegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// Terms of the robot-row basis (1 + 2p) and of the scene-row basis (2 + 2p).
inline int RobotBasis(int p) {
  return 1 + 2 * p;
}
inline int SceneBasis(int p) {
  return 2 + 2 * p;
}

// [1, ln|z - c|, Re zeta, Im zeta, ...] at a far scene point.
inline void SceneRow(const Vec2& z, const Vec2& c, double rho, int p, double* out) {
  const cd d = Z(z) - Z(c);
  const cd zeta = rho / d;
  cd pw = 1.0;
  out[0] = 1.0;
  out[1] = std::log(std::abs(d));
  for (int j = 1; j <= p; ++j) {
    pw *= zeta;
    out[2 * j] = pw.real();
    out[2 * j + 1] = pw.imag();
  }
}

// The robot's rows on the local basis, [1, Re xi, Im xi, Re xi^2, ...] at each element's
// midpoint, into P's rows, and the multipole coefficients of each robot element's G and H (on
// the scene-row basis) into Mom's columns and mrhs as ScatterPair puts them. Every element's
// terms are a chain of complex products (xi^k, A^(k+1), B^(k+1)); the chains are independent,
// so the terms are computed term by term across the elements, a loop that runs on vectors
// instead of waiting on one chain at a time. The complex products are written out in real
// arithmetic as the compiler forms them ((a c - b d) + i (a d + b c); no fused multiply-add),
// for finite values the same bits as std::complex's; built for AVX2 and for the baseline, as
// SeriesRow is (neither fuses the multiply-adds: the same bits on either).
void RobotExpansions(const Mesh& mesh, const Layout& layout, int e0, int e1, int nS, const Vec2& c,
                     double rho, double log_scale, int p, Eigen::MatrixXd& P, Eigen::MatrixXd& Mom,
                     Eigen::VectorXd& mrhs);

// Local-expansion coefficients (on the robot-row basis) of a far scene element's G and H.
void SceneElementLocal(const Element& e, const Vec2& c, double rho, double log_scale, int p,
                       Eigen::VectorXd& g, Eigen::VectorXd& h);

}  // namespace efish::bem::detail
