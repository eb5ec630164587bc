#include "fast_expansions.h"

#include <cstddef>
#include <vector>

#include "efish/bem/kernels.h"

namespace efish::bem::detail {

__attribute__((target_clones("avx512f", "avx2", "default"))) void RobotExpansions(
    const Mesh& mesh, const Layout& layout, int e0, int e1, int nS, const Vec2& c, double rho,
    double log_scale, int p, Eigen::MatrixXd& P, Eigen::MatrixXd& Mom, Eigen::VectorXd& mrhs) {
  const int n = e1 - e0, rB = SceneBasis(p);
  struct Scratch {
    std::vector<double> xr, xi, pr, pi, Ar, Ai, Br, Bi, Akr, Aki, Bkr, Bki, nr, ni, tr, ti, G, H;
    std::vector<int> row;
  };
  thread_local Scratch w;
  for (std::vector<double>* v : {&w.xr, &w.xi, &w.pr, &w.pi, &w.Ar, &w.Ai, &w.Br, &w.Bi, &w.Akr,
                                 &w.Aki, &w.Bkr, &w.Bki, &w.nr, &w.ni, &w.tr, &w.ti})
    v->resize(n);
  w.G.assign(static_cast<std::size_t>(rB) * n, 0.0);  // term k of element e at k n + e
  w.H.assign(static_cast<std::size_t>(rB) * n, 0.0);
  w.row.resize(n);
  double* G = w.G.data();
  double* H = w.H.data();
  for (int e = 0; e < n; ++e) {
    const Element& el = mesh.elements[e0 + e];
    w.row[e] = layout.primary[e0 + e] - nS;
    const cd xi = (Z(el.Midpoint()) - Z(c)) / rho;
    w.xr[e] = xi.real();
    w.xi[e] = xi.imag();
    w.pr[e] = 1.0;
    w.pi[e] = 0.0;
    const double L = el.Length();
    const cd tau_c = std::conj((Z(el.b) - Z(el.a)) / L);
    const cd t = rho * tau_c;
    w.tr[e] = t.real();
    w.ti[e] = t.imag();
    const cd A = (Z(el.a) - Z(c)) / rho, B = (Z(el.b) - Z(c)) / rho;
    w.Ar[e] = w.Akr[e] = A.real();  // A^(k+1), B^(k+1) start at k = 0
    w.Ai[e] = w.Aki[e] = A.imag();
    w.Br[e] = w.Bkr[e] = B.real();
    w.Bi[e] = w.Bki[e] = B.imag();
    const cd nu0 = B - A;
    w.nr[e] = nu0.real();
    w.ni[e] = nu0.imag();
    G[e] = kInv2Pi * L * log_scale;
    G[n + e] = -kInv2Pi * L;
    P(w.row[e], 0) = 1.0;
  }
  for (int j = 1; j <= p; ++j) {
    const double up = static_cast<double>(j + 1), down = static_cast<double>(j);
    double* Pr = P.col(2 * j - 1).data();
    double* Pi = P.col(2 * j).data();
    double *G0 = G + 2 * j * n, *G1 = G0 + n, *H0 = H + 2 * j * n, *H1 = H0 + n;
    const int* row = w.row.data();
#pragma omp simd
    for (int e = 0; e < n; ++e) {
      const double pr = w.pr[e] * w.xr[e] - w.pi[e] * w.xi[e];
      const double pi = w.pr[e] * w.xi[e] + w.pi[e] * w.xr[e];
      w.pr[e] = pr;
      w.pi[e] = pi;
      const double akr = w.Akr[e] * w.Ar[e] - w.Aki[e] * w.Ai[e];
      const double aki = w.Akr[e] * w.Ai[e] + w.Aki[e] * w.Ar[e];
      const double bkr = w.Bkr[e] * w.Br[e] - w.Bki[e] * w.Bi[e];
      const double bki = w.Bkr[e] * w.Bi[e] + w.Bki[e] * w.Br[e];
      w.Akr[e] = akr;
      w.Aki[e] = aki;
      w.Bkr[e] = bkr;
      w.Bki[e] = bki;
      const double nur = (bkr - akr) / up, nui = (bki - aki) / up;  // nu_j
      const double alr = (w.tr[e] * nur - w.ti[e] * nui) / down;    // alpha_j = t nu_j / j
      const double ali = (w.tr[e] * nui + w.ti[e] * nur) / down;
      G0[e] = kInv2Pi * alr;
      G1[e] = -kInv2Pi * ali;
      H0[e] = kInv2Pi * w.ni[e];  // beta_j = nu_(j-1)
      H1[e] = kInv2Pi * w.nr[e];
      w.nr[e] = nur;
      w.ni[e] = nui;
    }
    for (int e = 0; e < n; ++e) {  // P's rows are the robot's unknowns, in any order
      Pr[row[e]] = w.pr[e];
      Pi[row[e]] = w.pi[e];
    }
  }
  // Into Mom's columns and mrhs as ScatterPair puts a mixed boundary's pairs (-G into a
  // Dirichlet element's column and -H x datum into the right-hand side, else H and G x datum),
  // eight elements at a time so that both the terms (rows of G and H) and the columns are read
  // and written a cache line at a time; each right-hand side term sums the elements in order,
  // those with a nonzero datum only (a zero added to a sum from +0 leaves its bits).
  constexpr int kTile = 8;
  for (int t0 = 0; t0 < n; t0 += kTile) {
    const int t1 = std::min(n, t0 + kTile);
    double* cols[kTile];
    bool dirichlet[kTile];
    double datum[kTile];
    bool any_data = false;
    for (int e = t0; e < t1; ++e) {
      const Element& el = mesh.elements[e0 + e];
      cols[e - t0] = Mom.col(w.row[e]).data();
      dirichlet[e - t0] = el.bc.type == Bc::kDirichlet;
      datum[e - t0] = el.bc.value;
      any_data = any_data || el.bc.value != 0.0;
    }
    for (int k = 0; k < rB; ++k) {
      const double *g = G + static_cast<std::ptrdiff_t>(k) * n,
                   *h = H + static_cast<std::ptrdiff_t>(k) * n;
      for (int e = t0; e < t1; ++e) cols[e - t0][k] += dirichlet[e - t0] ? -g[e] : h[e];
      if (!any_data) continue;
      double r = mrhs(k);
      for (int e = t0; e < t1; ++e) {
        if (datum[e - t0] == 0.0) continue;
        r += dirichlet[e - t0] ? -h[e] * datum[e - t0] : g[e] * datum[e - t0];
      }
      mrhs(k) = r;
    }
  }
}

void SceneElementLocal(const Element& e, const Vec2& c, double rho, double log_scale, int p,
                       Eigen::VectorXd& g, Eigen::VectorXd& h) {
  const double L = e.Length();
  const cd tau_c = std::conj((Z(e.b) - Z(e.a)) / L);
  const cd A = (Z(e.a) - Z(c)) / rho, B = (Z(e.b) - Z(c)) / rho;
  const cd iA = 1.0 / A, iB = 1.0 / B;
  g.setZero(RobotBasis(p));
  h.setZero(RobotBasis(p));
  const Layers at_c = StraightLayers(c, e.a, e.b, log_scale, false);
  g(0) = at_c.single;
  h(0) = at_c.dbl;
  cd kappa_prev = std::log(B / A);  // kappa_0
  cd iAk = 1.0, iBk = 1.0;
  for (int k = 1; k <= p; ++k) {
    iAk *= iA;
    iBk *= iB;
    const cd kappa_k = (iAk - iBk) / static_cast<double>(k);
    const cd alpha = rho * tau_c * kappa_prev / static_cast<double>(k);
    g(2 * k - 1) = kInv2Pi * alpha.real();
    g(2 * k) = -kInv2Pi * alpha.imag();
    h(2 * k - 1) = -kInv2Pi * kappa_k.imag();
    h(2 * k) = -kInv2Pi * kappa_k.real();
    kappa_prev = kappa_k;
  }
}

}  // namespace efish::bem::detail
