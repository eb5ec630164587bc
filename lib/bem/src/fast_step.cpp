#include "efish/bem/fast_step.h"

#include <omp.h>

#include <Eigen/LU>
#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdint>
#include <future>
#include <limits>
#include <optional>
#include <span>
#include <system_error>
#include <vector>

#include "dense.h"
#include "efish/bem/kernels.h"
#include "efish/core/error.h"
#include "efish/core/gmres.h"
#include "element_table.h"
#include "gemv.h"
#include "pair_scatter.h"
#include "rows.h"

namespace efish::bem {

// The expansions (docs/bem.md, "The fast step"), in complex coordinates z = x + iy, for a
// straight element [a, b] with unit tangent tau = (b - a) / L and a centre c; rho scales the
// coordinates so that every power stays bounded: W = (w - c) / rho.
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

namespace {

using cd = std::complex<double>;
constexpr double kInv2Pi = 0.5 / kPi;
// The exact blocks' kernels are KernelRow(KernelPath::kAngleSeries)'s, computed on element
// tables (SeriesRow, element_table.h): the same numbers, fewer operations per pair.

cd Z(const Vec2& v) {
  return {v.x(), v.y()};
}

double SegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// Terms of the robot-row basis (1 + 2p) and of the scene-row basis (2 + 2p).
int RobotBasis(int p) {
  return 1 + 2 * p;
}
int SceneBasis(int p) {
  return 2 + 2 * p;
}

// [1, ln|z - c|, Re zeta, Im zeta, ...] at a far scene point.
void SceneRow(const Vec2& z, const Vec2& c, double rho, int p, double* out) {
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

// Local-expansion coefficients (on the robot-row basis) of a far scene element's G and H.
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

// out = A B with B's columns in fixed blocks shared among the assembly team (rows.h), each
// block a serial product (dense.h): a centre's products use both cores and give the same bits on
// any number of threads (the blocks do not depend on it). Once `cancel` is set, the blocks not
// begun are skipped (the product is then incomplete, and dropped by the caller).
void ColumnBlockedProduct(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::MatrixXd& out,
                          const std::atomic<bool>* cancel = nullptr) {
  constexpr int kBlock = 24;
  const int cols = static_cast<int>(B.cols()), rows = static_cast<int>(A.rows());
  const int inner = static_cast<int>(A.cols());
  out.resize(rows, cols);
  ForEachRow(0, (cols + kBlock - 1) / kBlock, [&](int j) {
    if (cancel && cancel->load(std::memory_order_relaxed)) return;
    const int c0 = j * kBlock, w = std::min(kBlock, cols - c0);
    dense::Gemm(rows, w, inner, 1.0, A.data(), rows, false, B.col(c0).data(), inner, false,
                out.col(c0).data(), rows, false);
  });
}

// Where the robot is heading: its box centre this many steps on at the last step's pace.
constexpr double kStepsAhead = 20.0;

int Terms(const FastStepOptions& o) {
  return std::max(1, static_cast<int>(std::ceil(std::log(o.tolerance) / std::log(o.ratio))) - 1);
}

}  // namespace

// What a centre keeps: the scene split into near (exact) and far (expanded) elements, and the
// products through the factored scene that do not depend on where the robot is in the disc.
struct FastStepSolver::Centre {
  Vec2 c;
  std::vector<std::pair<int, int>> runs;  // near scene elements, as index ranges
  // Per near element, in the runs' order: its row in Bn (or -1), and how a robot row's pair
  // with it enters Cn and the right-hand side (ScatterPair's rule, its columns through col_map).
  struct NearColumns {
    enum Kind { kDirichlet, kNeumann, kFloating, kTransmission } kind;
    int a = -1, b = -1;  // the columns of -G or H (primary), and of the second unknown
    double value = 0.0;
  };
  std::vector<int> near_elements;  // the near elements themselves
  std::vector<int> near_rows;
  std::vector<NearColumns> near_cols;
  int near = 0;
  std::vector<int> I, J;              // near rows (primary rows), near columns (all they touch)
  std::vector<int> row_map, col_map;  // static index -> position in I / J, else -1
  Eigen::MatrixXd K;                  // Gamma' A^-1 Phi'          (rC' x rB')
  Eigen::VectorXd tb;                 // Gamma' A^-1 b_static       (rC')
  Eigen::VectorXd gamma;   // far scene data into the robot rows, on the robot basis (rC')
  Eigen::MatrixXd V1;      // A^-1 Phi'                  (nS x rB')
  Eigen::MatrixXd T1_I;    // (Gamma' A^-1)(:, I)        (rC' x nI)
  Eigen::MatrixXd V1_J;    // (A^-1 Phi')(J, :)          (nJ x rB')
  Eigen::MatrixXd inv_JI;  // A^-1(J, I)
  Eigen::VectorXd xb_J;    // (A^-1 b_static)(J)
};

// A centre prepared by a background thread: its node, the global rows it is for, the combined
// mesh and layout it reads (copies: the step's change under it), and the thread's result. The
// future is the last member: it is waited for before the copies go.
struct FastStepSolver::Ahead {
  Node node;
  int key = -1;
  Mesh combined;
  Layout layout;
  std::atomic<bool> cancel{false};  // set when the centre is no longer wanted: the thread stops
  std::future<std::unique_ptr<Centre>> centre;
  ~Ahead() {
    cancel = true;
    if (centre.valid()) centre.wait();
  }
};

// A step's robot unknowns as the next steps need them: per robot element its key, half
// length, boundary condition and unknown; and what was kept of that step (its solution, and the
// LU factors of its system when they were formed).
struct StepRecord {
  // Per robot element: its key's part and local midpoint, its boundary condition's type and
  // electrode as one number, and its half length (arrays, for PairUnknowns's search).
  std::vector<int> part;
  std::vector<double> lx, ly;
  std::vector<std::int64_t> kind;
  std::vector<double> half;
  std::vector<int> unknown;  // robot-local unknown of each robot element
  int constant = -1;         // robot-local unknown of C, or -1
  int size = 0;              // robot-local unknowns (with the augmentation row)
  Eigen::VectorXd y;         // the step's robot-local solution
  Eigen::MatrixXf inverse;   // its system's inverse, in single precision (the preconditioner)
};

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The robot's own kernel values (KernelRow's, without the jump) at a step, for the next step:
// per robot element its key, and G, H over (collocation element, source element), in the
// top-left n x n of matrices that only grow. Two buffers, swapped at each step, so that a step
// allocates nothing once they have grown.
struct SelfKernels {
  struct Entry {
    std::vector<BodyKey> keys;
    RowMatrix G, H;
  };
  Entry last, next;
  bool has_last = false;
  ElementTable table;  // this step's robot elements
  // Per robot element: its unknown's column in the block, its condition and datum.
  std::vector<int> col;
  std::vector<char> dirichlet;
  std::vector<double> value;
  std::vector<int> kept_part;  // AddRobotSelf's, per element
  // A row's columns as runs: [m0, m1) computed (src < 0), or copied from the last step's
  // columns src, src + 1, ... Per part, for its rows that are kept (`parts` holds the parts,
  // `runs` their runs, in the same order), and for the rows that are not (`fresh`).
  struct Run {
    int m0, m1, src;
  };
  std::vector<int> parts;
  std::vector<std::vector<Run>> runs;
  std::vector<Run> fresh;
  std::vector<const std::vector<Run>*> row_runs;  // per row: its part's runs, or fresh
  std::vector<std::uint64_t> take_g;  // all ones where dirichlet (the column takes -G), else 0
  std::vector<int> with_data;         // the elements whose datum is not zero
};

namespace {

// Ends closer than this (in a part's frame) are the same point moved rigidly: the outline is
// built from the link frames, so a rigid point's body coordinates differ by round-off only.
constexpr double kSameEnd_m = 1e-13;

// Matches this step's robot elements i < n with the last ones j < n_old, both meshes following
// the outline in order: for each i, among the j within a window about the predicted position
// (one past the previous match) and not matched yet, the one with the least distance(i, j)
// (infinity: not a candidate); -1 where there is none.
template <class Distance>
std::vector<int> MatchAlongOutline(int n, int n_old, const Distance& distance) {
  constexpr int kWindow = 16;
  std::vector<int> out(n, -1);
  std::vector<char> used(n_old, 0);
  int predicted = 0;
  for (int i = 0; i < n; ++i) {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int j = std::max(0, predicted - kWindow); j < std::min(n_old, predicted + kWindow + 1);
         ++j) {
      if (used[j]) continue;
      const double d = distance(i, j);
      if (d < best_d) {
        best = j;
        best_d = d;
      }
    }
    if (best >= 0) {
      used[best] = 1;
      out[i] = best;
      predicted = best + 1;
    } else {
      predicted = std::min(n_old - 1, predicted + 1);
    }
  }
  return out;
}

// exact[i]: the element of the last step that this step's element i is, moved rigidly with its
// part (both ends within kSameEnd_m: compared squared), else -1.
std::vector<int> ExactMatches(const std::vector<BodyKey>& last, std::span<const BodyKey> keys) {
  return MatchAlongOutline(
      static_cast<int>(keys.size()), static_cast<int>(last.size()), [&](int i, int j) {
        const BodyKey &k = keys[i], &o = last[j];
        if (!k.ends || !o.ends || o.part != k.part) return std::numeric_limits<double>::infinity();
        // squared: the same order and test, without two square roots
        // for each of the window's candidates
        const double d2 = std::max((o.a - k.a).squaredNorm(), (o.b - k.b).squaredNorm());
        return d2 <= kSameEnd_m * kSameEnd_m ? d2 : std::numeric_limits<double>::infinity();
      });
}

// One row's pairs with the robot's elements (kernel values G, H without the jump; `self`: the
// robot element whose row it is, or -1) into the row's entries of the robot's columns (a
// contiguous row `out`, the robot's columns consecutive from rc.col[0]: AddRobotSelf checks
// it), as ScatterRow puts them for a mixed boundary: -G or H + jump in the column, the datum's
// term added to `rhs` in column order. Returns the row's right-hand side. The data's terms are
// added only for the elements with a nonzero datum: a term G * 0 is a zero, and adding a zero
// to a sum that started at +0 leaves its bits as they are. With `assign`, the entries are
// written as 0 + value (the bits of a value added to a zeroed entry) over whatever was there.
__attribute__((target_clones("avx512f", "avx2", "default"))) double ScatterOnRobotColumns(
    const SelfKernels& rc, const double* G, const double* H, int self, double* out, double rhs,
    bool assign = false) {
  const int n = static_cast<int>(rc.col.size());
  const char* dirichlet = rc.dirichlet.data();
  double* o = out + rc.col[0];
  // Both values formed, one kept by a bit mask: GCC does not turn a choice between two
  // computed doubles into a vector blend (the arithmetic could trap), a mask it does.
  auto entry = [&](int m) {
    const double g = -G[m], Hm = H[m] + (m == self ? 0.5 : 0.0);
    const std::uint64_t take_g = rc.take_g[m];
    return std::bit_cast<double>((std::bit_cast<std::uint64_t>(g) & take_g) |
                                 (std::bit_cast<std::uint64_t>(Hm) & ~take_g));
  };
  if (assign) {
#pragma omp simd
    for (int m = 0; m < n; ++m) o[m] = 0.0 + entry(m);
  } else {
#pragma omp simd
    for (int m = 0; m < n; ++m) o[m] += entry(m);
  }
  for (const int m : rc.with_data) {
    const double Hm = H[m] + (m == self ? 0.5 : 0.0);
    rhs += dirichlet[m] ? -Hm * rc.value[m] : G[m] * rc.value[m];
  }
  return rhs;
}

// The robot's own block [e0, e1)^2 into `blk`, which holds the block's transpose (so that each
// row is written into a contiguous column): a pair of elements that are both the last
// step's elements moved rigidly with one part keeps the last step's kernel values; the others
// are computed (SeriesRow on the runs of columns between kept ones, which gives the values a
// whole row would). The values used are left in self.next for the next step. The block's
// entries of the pairs are written, not added (their earlier values are not read: the caller
// need not zero them).
void AddRobotSelf(const Mesh& mesh, const Layout& layout, double ls, int e0, int e1,
                  std::span<const BodyKey> keys, SelfKernels& self, Block& blk,
                  FastStepStats& stats) {
  const int n = e1 - e0;
  const bool keep = self.has_last && static_cast<int>(keys.size()) == n;
  const std::vector<int> exact = keep ? ExactMatches(self.last.keys, keys) : std::vector<int>();
  SelfKernels::Entry& next = self.next;
  next.keys.assign(keys.begin(), keys.end());
  if (next.G.rows() < n) {  // grown with headroom: the robot's element count varies a little
    next.G.resize(n + 16, n + 16);
    next.H.resize(n + 16, n + 16);
  }
  const SelfKernels::Entry& last = self.last;
  // The robot's boundaries are mixed (FastStepSolver::Solve): one unknown per element, and a
  // pair goes in as ScatterRow puts it (-G or H + jump in the column, the datum's term in the
  // right-hand side, in column order).
  self.table.Assign(mesh, e0, e1, ls);
  const ElementTable& table = self.table;
  self.col.resize(n);
  self.dirichlet.resize(n);
  self.value.resize(n);
  for (int m = 0; m < n; ++m) {
    const Element& e = mesh.elements[e0 + m];
    self.col[m] = layout.primary[e0 + m] - blk.col0;
    self.dirichlet[m] = e.bc.type == Bc::kDirichlet;
    self.value[m] = e.bc.value;
    const int r = layout.primary[e0 + m] - blk.row0;
    // One unknown per element, consecutive (the robot's boundaries are mixed), in the block.
    if (!blk.transposed || self.col[m] != self.col[0] + m || self.col[m] < 0 ||
        self.col[m] >= blk.A.rows() || r < 0 || r >= blk.A.cols() ||
        mesh.boundaries[e.boundary].kind != BoundaryKind::kMixed) {
      throw InternalError("FastStepSolver: a robot element outside the robot's block");
    }
  }
  self.with_data.clear();
  self.take_g.resize(n);
  for (int m = 0; m < n; ++m) {
    self.take_g[m] = self.dirichlet[m] ? ~std::uint64_t{0} : 0;
    if (self.value[m] != 0.0) self.with_data.push_back(m);
  }
  // Per element, its part when it is one of the last step's moved rigidly, else a value no part
  // has: a pair is kept when both are and the parts agree.
  constexpr int kNotKept = std::numeric_limits<int>::min();
  self.kept_part.assign(n, kNotKept);
  if (keep)
    for (int m = 0; m < n; ++m)
      if (exact[m] >= 0) self.kept_part[m] = keys[m].part;
  // The runs of the columns kept with a row of each part: the columns of that part that are
  // kept (a run cut where the last step's columns are not consecutive), the others computed
  // between them (the same runs for every row of the part).
  self.fresh.assign(1, {0, n, -1});
  self.parts.clear();
  for (int m = 0; m < n; ++m) {
    const int part = self.kept_part[m];
    if (part == kNotKept ||
        std::find(self.parts.begin(), self.parts.end(), part) != self.parts.end()) {
      continue;
    }
    if (self.runs.size() <= self.parts.size()) self.runs.emplace_back();
    std::vector<SelfKernels::Run>& runs = self.runs[self.parts.size()];
    self.parts.push_back(part);
    runs.clear();
    for (int j = 0; j < n;) {
      const bool k = self.kept_part[j] == part;
      int j1 = j + 1;
      if (k) {
        while (j1 < n && self.kept_part[j1] == part && exact[j1] == exact[j1 - 1] + 1) ++j1;
      } else {
        while (j1 < n && self.kept_part[j1] != part) ++j1;
      }
      runs.push_back({j, j1, k ? exact[j] : -1});
      j = j1;
    }
  }
  // The runs of each row (in self.runs, or self.fresh), and the pairs kept.
  self.row_runs.resize(n);
  long kept = 0;
  for (int i = 0; i < n; ++i) {
    const int part = self.kept_part[i];  // kNotKept unless kept
    const auto at = std::find(self.parts.begin(), self.parts.end(), part);
    self.row_runs[i] = part == kNotKept ? &self.fresh : &self.runs[at - self.parts.begin()];
    for (const auto& run : *self.row_runs[i])
      if (run.src >= 0) kept += run.m1 - run.m0;
  }
  ForEachRow(0, n, [&](int i) {
    double* G = next.G.row(i).data();
    double* H = next.H.row(i).data();
    const int oi = keep ? exact[i] : -1;
    for (const auto& [m0, m1, src] : *self.row_runs[i]) {
      if (src >= 0) {
        std::copy_n(&last.G(oi, src), m1 - m0, G + m0);
        std::copy_n(&last.H(oi, src), m1 - m0, H + m0);
      } else {
        SeriesRow(table, table.mx[i], table.my[i], i, m0, m1, G + m0, H + m0);
      }
    }
    const int r = layout.primary[e0 + i] - blk.row0;
    blk.b(r) = ScatterOnRobotColumns(self, G, H, i, blk.A.col(r).data(), blk.b(r), true);
  });
  std::swap(self.last, self.next);
  self.has_last = !keys.empty();
  stats.self_pairs += static_cast<long>(n) * n;
  stats.kept_pairs += kept;
}

// The unknowns of this step's robot system paired with those of `f`: out[i] is the earlier
// unknown of this step's unknown i, or -1. Elements are paired by BodyKey (same part, same
// boundary condition, midpoints within half an element), each earlier one at most once; the
// search runs along the outline from the previous pair, as both meshes follow it in order.
std::vector<int> PairUnknowns(const StepRecord& f, const StepRecord& now, int size, bool aug) {
  const int n = static_cast<int>(now.part.size());
  const std::vector<int> match =
      MatchAlongOutline(n, static_cast<int>(f.part.size()), [&](int i, int j) {
        if (f.part[j] != now.part[i] || f.kind[j] != now.kind[i])
          return std::numeric_limits<double>::infinity();
        // squared: the same order, without a square root for each of the window's candidates
        const double dx = f.lx[j] - now.lx[i], dy = f.ly[j] - now.ly[i];
        const double d2 = dx * dx + dy * dy;
        const double h = std::min(now.half[i], f.half[j]);
        return d2 < h * h ? d2 : std::numeric_limits<double>::infinity();
      });
  std::vector<int> out(size, -1);
  for (int i = 0; i < n; ++i)
    if (match[i] >= 0) out[now.unknown[i]] = f.unknown[match[i]];
  if (now.constant >= 0 && f.constant >= 0) out[now.constant] = f.constant;
  if (aug) out[size - 1] = f.size - 1;
  return out;
}

// The unknowns of the elements without an earlier value in y (guess[unknown] < 0: elements new
// near the joints) start from the mean of the nearest elements before and after them along the
// outline (within 8) that have one and the same part and condition, or the one of the two there
// is. (From zero, their residual was ~96 % of the first one's in the default run, and the
// iterations 8.3 a step instead of 8.0.)
void FillFromNeighbours(const StepRecord& now, const std::vector<int>& guess, Eigen::VectorXd& y) {
  constexpr int kReach = 8;
  const int n = static_cast<int>(now.part.size());
  auto valued = [&](int j, int of) {
    return j >= 0 && j < n && guess[now.unknown[j]] >= 0 && now.part[j] == now.part[of] &&
           now.kind[j] == now.kind[of];
  };
  for (int i = 0; i < n; ++i) {
    if (guess[now.unknown[i]] >= 0) continue;
    int before = i - 1, after = i + 1;
    while (before >= 0 && before > i - kReach && !valued(before, i)) --before;
    while (after < n && after < i + kReach && !valued(after, i)) ++after;
    const bool b = valued(before, i), a = valued(after, i);
    double& v = y(now.unknown[i]);
    if (b && a) {
      v = 0.5 * (y(now.unknown[before]) + y(now.unknown[after]));
    } else if (b || a) {
      v = y(now.unknown[b ? before : after]);
    }
  }
}

// This step's robot elements as a StepRecord (without its solution): built once a step, paired
// with the earlier records and then kept.
StepRecord Record(const Mesh& combined, const Layout& layout, int e0, int e1, int nS, int size,
                  std::span<const BodyKey> keys) {
  StepRecord r;
  for (int l = e0; l < e1; ++l) {
    const Element& e = combined.elements[l];
    const BodyKey& key = keys[l - e0];
    r.half.push_back(0.5 * e.Length());
    r.unknown.push_back(layout.primary[l] - nS);
    r.part.push_back(key.part);
    r.lx.push_back(key.local.x());
    r.ly.push_back(key.local.y());
    r.kind.push_back(static_cast<std::int64_t>(static_cast<std::uint64_t>(e.bc.type) << 32 |
                                               static_cast<std::uint32_t>(e.bc.electrode)));
  }
  r.constant = layout.constant >= nS ? layout.constant - nS : -1;
  r.size = size;
  return r;
}

}  // namespace

// The scene's factorisation, like every product of the fast step, on the caller's thread alone
// (threads.h): the step's numbers do not depend on the thread count.
FastStepSolver::FastStepSolver(Mesh scene, SolveOptions options, FastStepOptions fast)
    : reuse_([&] {
        const SerialProducts serial;
        return StepSolver(std::move(scene), options);
      }()),
      options_(std::move(options)),
      fast_(fast) {
  const SerialProducts serial;
  if (!(fast_.ratio > 0.0 && fast_.ratio < 1.0)) {
    throw InputError("FastStepSolver: ratio must lie in (0, 1)");
  }
  if (!(fast_.tolerance > 0.0 && fast_.tolerance < 1.0)) {
    throw InputError("FastStepSolver: tolerance must lie in (0, 1)");
  }
  if (!(fast_.margin >= 1.0) || !(fast_.spacing_m >= 0.0) || fast_.max_centres < 1) {
    throw InputError("FastStepSolver: margin >= 1, spacing_m >= 0 and max_centres >= 1");
  }
  if (!(fast_.gmres_tolerance > 0.0 && fast_.gmres_tolerance < 1.0) ||
      fast_.gmres_max_iterations < 1) {
    throw InputError("FastStepSolver: gmres_tolerance in (0, 1), gmres_max_iterations >= 1");
  }
  stats_.terms = Terms(fast_);
  scene_table_ = std::make_unique<ElementTable>();
  scene_table_->Assign(reuse_.scene(), 0, reuse_.scene().size(), reuse_.log_scale());
  if (reuse_.static_unknowns() > 0) xb_ = reuse_.scene_inverse() * reuse_.static_rhs();
}

FastStepSolver::~FastStepSolver() = default;

const FastStepSolver::Centre& FastStepSolver::CentreAt(Node node, const Layout& layout) {
  auto it = centres_.find(node);
  if (it != centres_.end()) return *it->second;
  Keep(node, MakeCentre(node, combined_, layout));
  return *centres_.at(node);
}

void FastStepSolver::AdoptAhead(Node node) {
  if (!ahead_) return;
  if (ahead_->centre.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
    // Not done: a step does not wait for a thread that runs only on idle cores (on a busy
    // machine it may hardly run); when it is this step's centre, the step makes it itself.
    if (ahead_->node == node) ahead_->cancel = true;
    return;
  }
  const std::unique_ptr<Ahead> a = std::move(ahead_);
  std::unique_ptr<Centre> centre = a->centre.get();  // null when cancelled
  if (centre && a->key == global_key_ && !centres_.contains(a->node)) {
    Keep(a->node, std::move(centre));
    ++stats_.centres_ahead;
  }
}

void FastStepSolver::FinishAhead() {
  if (!ahead_) return;
  ahead_->centre.wait();
  AdoptAhead(ahead_->node);
}

void FastStepSolver::PrepareAhead(Node node, const Vec2& mid, const Layout& layout) {
  const Vec2 pace = last_mid_ ? Vec2(mid - *last_mid_) : Vec2::Zero();
  last_mid_ = mid;
  if (ahead_ || AssemblyThreads() <= 1) return;
  // The neighbour nearest the point ahead, if that point is nearer to it than to this node.
  const Vec2 target = mid + kStepsAhead * pace;
  double best_d = (target - NodePoint(node)).norm();
  std::optional<Node> best;
  for (long dx = -1; dx <= 1; ++dx) {
    for (long dy = -1; dy <= 1; ++dy) {
      const Node n{node.first + dx, node.second + dy};
      if (n == node || centres_.contains(n)) continue;
      const double d = (target - NodePoint(n)).norm();
      if (d < best_d) {
        best_d = d;
        best = n;
      }
    }
  }
  if (!best) return;
  auto a = std::make_unique<Ahead>();
  a->node = *best;
  a->key = global_key_;
  a->combined = combined_;
  a->layout = layout;
  try {
    a->centre = std::async(std::launch::async, [this, a = a.get()] {
      BecomeBackgroundThread();
      const SerialProducts serial;
      return MakeCentre(a->node, a->combined, a->layout, &a->cancel);
    });
  } catch (const std::system_error&) {
    return;  // no thread to be had: the steps make their centres themselves
  }
  ahead_ = std::move(a);
}

Vec2 FastStepSolver::NodePoint(Node node) const {
  return Vec2(spacing_ * static_cast<double>(node.first),
              spacing_ * static_cast<double>(node.second));
}

void FastStepSolver::Keep(Node node, std::unique_ptr<Centre> centre) {
  if (static_cast<int>(centres_.size()) >= fast_.max_centres) centres_.clear();
  centres_[node] = std::move(centre);
  ++stats_.centres;
}

// Reads only what is fixed once the first step is made (the scene, its factors, the options, p,
// rho and the grid) and its arguments: it may run on a background thread beside a step. Null
// when `cancel` was set before it was done.
std::unique_ptr<FastStepSolver::Centre> FastStepSolver::MakeCentre(
    Node node, const Mesh& combined, const Layout& layout, const std::atomic<bool>* cancel) const {
  auto centre = std::make_unique<Centre>();
  Centre& C = *centre;
  const Mesh& scene = reuse_.scene();
  const Eigen::MatrixXd& inv = reuse_.scene_inverse();
  const int nS = reuse_.static_unknowns(), e0 = scene.size(), e1 = combined.size();
  const int p = stats_.terms, rC = RobotBasis(p), rB = SceneBasis(p);
  const double rho = stats_.rho_m, R = rho / fast_.ratio, ls = reuse_.log_scale();
  C.c = NodePoint(node);

  // Near elements: any point within R of the centre.
  std::vector<char> near(e0, 0);
  for (int m = 0; m < e0; ++m) {
    const Element& e = scene.elements[m];
    near[m] = SegmentDistance(C.c, e.a, e.b) < R;
  }
  C.row_map.assign(nS, -1);
  C.col_map.assign(nS, -1);
  auto touch = [&](int col) {
    if (col >= 0 && col < nS && C.col_map[col] < 0) {
      C.col_map[col] = static_cast<int>(C.J.size());
      C.J.push_back(col);
    }
  };
  for (int m = 0; m < e0; ++m) {
    if (!near[m]) continue;
    if (C.runs.empty() || C.runs.back().second != m) C.runs.push_back({m, m});
    C.runs.back().second = m + 1;
    ++C.near;
    const int row = layout.primary[m];
    if (row < nS && C.row_map[row] < 0) {
      C.row_map[row] = static_cast<int>(C.I.size());
      C.I.push_back(row);
    }
    touch(layout.primary[m]);
    touch(layout.transmission[m]);
    touch(layout.floating[scene.elements[m].boundary]);
  }
  auto mapped = [&](int col) { return col >= 0 && col < nS ? C.col_map[col] : -1; };
  for (const auto& [m0, m1] : C.runs) {
    for (int m = m0; m < m1; ++m) {
      const Element& e = scene.elements[m];
      const int row = layout.primary[m];
      C.near_elements.push_back(m);
      C.near_rows.push_back(row < nS ? C.row_map[row] : -1);
      Centre::NearColumns nc;
      nc.a = mapped(layout.primary[m]);
      nc.value = e.bc.value;
      switch (scene.boundaries[e.boundary].kind) {
        case BoundaryKind::kMixed:
          nc.kind = e.bc.type == Bc::kDirichlet ? nc.kDirichlet : nc.kNeumann;
          break;
        case BoundaryKind::kFloating:
          nc.kind = nc.kFloating;
          nc.b = mapped(layout.floating[e.boundary]);
          break;
        case BoundaryKind::kTransmission:
          nc.kind = nc.kTransmission;
          nc.b = mapped(layout.transmission[m]);
          break;
      }
      C.near_cols.push_back(nc);
    }
  }

  // The global rows and columns (the combined constant, the augmentation) on top of the bases.
  const int c = layout.constant;
  const int gc = c >= 0 ? 1 : 0, ga = reuse_.augmented() ? 1 : 0;
  const int rCg = rC + gc + ga, rBg = rB + gc + ga;
  Eigen::MatrixXd Gam = Eigen::MatrixXd::Zero(rCg, nS);
  C.gamma = Eigen::VectorXd::Zero(rCg);
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Zero(nS, rBg);
  Eigen::VectorXd g, h;
  std::vector<double> row(rB);
  for (int m = 0; m < e0; ++m) {
    if (near[m]) continue;
    const Element& e = scene.elements[m];
    SceneElementLocal(e, C.c, rho, ls, p, g, h);
    ScatterPair(
        scene, layout, m, g, h, [&](int col, const auto& v) { Gam.col(col).head(rC) += v; },
        [&](const auto& v) { C.gamma.head(rC) += v; });
    SceneRow(e.Midpoint(), C.c, rho, p, row.data());
    Phi.row(layout.primary[m]).head(rB) = Eigen::Map<const Eigen::RowVectorXd>(row.data(), rB);
  }
  if (gc) {
    // The constant's row over the scene's columns and its column over the scene's rows.
    Eigen::MatrixXd crow = Eigen::MatrixXd::Zero(1, nS), ccol = Eigen::MatrixXd::Zero(nS, 1);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(1), unused = Eigen::VectorXd::Zero(nS);
    Block row_blk{crow, rhs, c, 0};
    AddGlobalEntries(combined, layout, e0, e1, 0, e0, row_blk);
    Gam.row(rC) = crow.row(0);
    C.gamma(rC) = rhs(0);
    Block col_blk{ccol, unused, 0, c};
    AddGlobalEntries(combined, layout, 0, e0, e0, e1, col_blk);
    Phi.col(rB) = ccol.col(0);
  }
  if (ga) {
    const double u = 1.0 / std::sqrt(static_cast<double>(nS));
    Gam.row(rC + gc).setConstant(u);
    Phi.col(rB + gc).setConstant(-u);
  }

  // The products through the factored scene.
  ColumnBlockedProduct(inv, Phi, C.V1, cancel);
  ColumnBlockedProduct(Gam, C.V1, C.K, cancel);
  C.tb.noalias() = Gam * xb_;
  // A^-1's columns at the near rows are read in place at each step: a centre keeps only the
  // small slices, so that its memory stays ~ n_S x the expansion terms however many are near.
  ColumnBlockedProduct(Gam, Eigen::MatrixXd(inv(Eigen::all, C.I)), C.T1_I, cancel);
  if (cancel && cancel->load()) return nullptr;
  C.inv_JI = inv(C.J, C.I);
  C.V1_J = C.V1(C.J, Eigen::all);
  C.xb_J = xb_(C.J);
  return centre;
}

Solution FastStepSolver::Solve(const Mesh& robot, std::span<const BodyKey> keys) {
  const SerialProducts serial;
  if (!keys.empty() && static_cast<int>(keys.size()) != robot.size()) {
    throw InternalError("FastStepSolver: one body key per robot element, or none");
  }
  for (const auto& b : robot.boundaries) {
    if (b.outer || b.kind != BoundaryKind::kMixed) {
      throw InputError("FastStepSolver: the moving body must be a mixed (electrode/skin) boundary");
    }
  }
  auto by_reuse = [&] {  // the reuse path, counted
    ++stats_.fallbacks;
    factors_.reset();
    previous_.reset();
    if (self_) self_->has_last = false;
    Solution s = reuse_.Solve(robot);
    combined_ = reuse_.combined();
    return s;
  };
  if (reuse_.static_unknowns() == 0 || robot.elements.empty()) return by_reuse();  // no scene
  // The robot's box centre and radius; the first robot fixes the disc and the grid.
  Vec2 lo = robot.elements[0].a, hi = lo;
  for (const auto& e : robot.elements) {
    lo = lo.cwiseMin(e.a).cwiseMin(e.b);
    hi = hi.cwiseMax(e.a).cwiseMax(e.b);
  }
  const Vec2 mid = 0.5 * (lo + hi);
  if (stats_.rho_m == 0.0) {
    double radius = 0.0;
    for (const auto& e : robot.elements) radius = std::max(radius, (e.a - mid).norm());
    spacing_ = fast_.spacing_m > 0.0 ? fast_.spacing_m : 0.5 * radius;
    stats_.rho_m = fast_.margin * radius + spacing_ / std::sqrt(2.0);
  }
  const Node node{std::lround(mid.x() / spacing_), std::lround(mid.y() / spacing_)};
  const Vec2 c = NodePoint(node);
  for (const auto& e : robot.elements) {
    if ((e.a - c).norm() > stats_.rho_m || (e.b - c).norm() > stats_.rho_m) return by_reuse();
  }
  combined_ = reuse_.scene();
  Append(combined_, robot);
  const Layout layout = Layout::Of(combined_);
  const int key = (layout.constant >= 0 ? 1 : 0) + (layout.gauge ? 2 : 0);
  if (key != global_key_) {
    centres_.clear();
    factors_.reset();
    previous_.reset();
    global_key_ = key;
  }
  AdoptAhead(node);
  const Centre& C = CentreAt(node, layout);
  ++stats_.steps;
  stats_.near_elements = C.near;
  Solution s = SolveExpanded(C, layout, keys);
  PrepareAhead(node, mid, layout);
  return s;
}

Solution FastStepSolver::SolveExpanded(const Centre& C, const Layout& layout,
                                       std::span<const BodyKey> keys) {
  const int nS = reuse_.static_unknowns(), N = layout.size;
  const int e0 = reuse_.scene().size(), e1 = combined_.size();
  const bool aug = reuse_.augmented();
  const int nd = N - nS + (aug ? 1 : 0);
  const int p = stats_.terms, rC = RobotBasis(p), rB = SceneBasis(p);
  const int c = layout.constant, gc = c >= 0 ? 1 : 0;
  const int rCg = static_cast<int>(C.K.rows()), rBg = static_cast<int>(C.K.cols());
  const double rho = stats_.rho_m, ls = reuse_.log_scale();
  const int nI = static_cast<int>(C.I.size()), nJ = static_cast<int>(C.J.size());

  // Robot rows on the local basis (P) and robot columns on the multipole basis (Mom).
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(nd, rCg);
  Eigen::MatrixXd Mom = Eigen::MatrixXd::Zero(rBg, nd);
  Eigen::VectorXd mrhs = Eigen::VectorXd::Zero(rBg);
  // Exact blocks: the robot's own, and its couplings with the near scene elements.
  // D's transpose (Dt(c, r) = D(r, c)): the robot's own rows, filled one by one, are its
  // contiguous columns; GMRES multiplies by D with GemvTransposed. The expansions, which do not
  // depend on it, are made meanwhile by the helper thread where there is one.
  // AddRobotSelf writes every entry of the elements' rows and columns (their unknowns are
  // consecutive from `first`: it checks), so only the rest starts at zero.
  Eigen::MatrixXd Dt(nd, nd);
  {
    const int first = layout.primary[e0] - nS, n = e1 - e0, after = nd - first - n;
    if (first < 0 || after < 0) throw InternalError("FastStepSolver: the robot's unknowns");
    Dt.topRows(first).setZero();
    Dt.bottomRows(after).setZero();
    Dt.middleRows(first, n).leftCols(first).setZero();
    Dt.middleRows(first, n).rightCols(after).setZero();
  }
  Eigen::VectorXd bd = Eigen::VectorXd::Zero(nd);
  if (!self_) self_ = std::make_unique<SelfKernels>();
  Concurrently(
      [&] { RobotExpansions(combined_, layout, e0, e1, nS, C.c, rho, ls, p, P, Mom, mrhs); },
      [&] {
        Block blk{
            Dt.topLeftCorner(N - nS, N - nS), bd.head(N - nS), nS, nS, nullptr, nullptr, true};
        AddRobotSelf(combined_, layout, ls, e0, e1, keys, *self_, blk, stats_);
        AddGlobalEntries(combined_, layout, e0, e1, e0, e1, blk);
        AddIncident(combined_, layout, e0, e1, options_.incident, blk);
      });
  if (gc) {
    P(c - nS, rC) = 1.0;
    Mom(rB, c - nS) = 1.0;
  }
  if (aug) {
    P(nd - 1, rC + gc) = 1.0;
    Mom(rB + gc, nd - 1) = 1.0;
  }
  if (aug) Dt(nd - 1, nd - 1) = -1.0;
  // Bn and Cn, like D, kept as their transposes (Bnt = Bn^T, Cnt = Cn^T): each is filled one row
  // at a time (a near scene row over the robot's columns, a robot row over the near columns),
  // which is then a contiguous column; their products are GemvTransposed's.
  Eigen::MatrixXd Bnt = Eigen::MatrixXd::Zero(nd, nI), Cnt = Eigen::MatrixXd::Zero(nJ, nd);
  Eigen::VectorXd bn = Eigen::VectorXd::Zero(nI);
  {
    // AddElementPairs(kAngleSeries) both ways on the element tables, scattered as ScatterRow
    // would (no pair here is an element with itself, so no jump; no robot element shares a
    // boundary with a scene element, so no inside rows): the near scene rows over the robot's
    // columns, and the robot's rows over the near elements in the runs' order (each row's
    // right-hand side sums in the same order).
    const ElementTable &robot = self_->table, &scene = *scene_table_;
    const SelfKernels& rc = *self_;  // the robot's columns and data
    const int n = e1 - e0;
    ForEachRow(0, C.near, [&](int k) {
      const int r = C.near_rows[k];
      if (r < 0) return;
      thread_local std::vector<double> Gr, Hr;
      Gr.resize(n);
      Hr.resize(n);
      const int l = C.near_elements[k];
      SeriesRow(robot, scene.mx[l], scene.my[l], -1, 0, n, Gr.data(), Hr.data());
      bn(r) = ScatterOnRobotColumns(rc, Gr.data(), Hr.data(), -1, Bnt.col(r).data(), bn(r));
    });
    ForEachRow(0, n, [&](int i) {
      thread_local std::vector<double> Gr, Hr;
      Gr.resize(C.near);
      Hr.resize(C.near);
      for (int k = 0; const auto& [m0, m1] : C.runs) {
        SeriesRow(scene, robot.mx[i], robot.my[i], -1, m0, m1, Gr.data() + k, Hr.data() + k);
        k += m1 - m0;
      }
      const int r = rc.col[i];  // the robot's rows are its columns (Solve: square layout)
      double rhs = bd(r);
      auto add = [&](int col, double v) {
        if (col >= 0) Cnt(col, r) += v;
      };
      for (int k = 0; k < C.near; ++k) {
        const Centre::NearColumns& nc = C.near_cols[k];
        const double G = Gr[k], H = Hr[k] + 0.0;
        switch (nc.kind) {
          case nc.kDirichlet:
            add(nc.a, -G);
            rhs += -H * nc.value;
            break;
          case nc.kNeumann:
            add(nc.a, H);
            rhs += G * nc.value;
            break;
          case nc.kFloating:
            add(nc.a, -G);
            add(nc.b, H);
            break;
          case nc.kTransmission:
            add(nc.a, H);
            add(nc.b, -G);
            break;
        }
      }
      bd(r) = rhs;
    });
  }
  // What follows (GMRES or the factorization, and the way back to the scene) runs on this
  // thread alone: the caller may use the other cores meanwhile (threads.h).
  CoresFree();
  bd.noalias() += P * C.gamma;

  // Schur complement: C A^-1 B = P (K Mom + T1_I Bn) + Cn (V1_J Mom + inv_JI Bn), and the same
  // with the static right-hand side b_static + Phi' mrhs + (bn on the near rows).
  {
    Eigen::VectorXd z1 = C.tb + C.K * mrhs, z2 = C.xb_J + C.V1_J * mrhs;
    if (nI > 0) {
      z1.noalias() += C.T1_I * bn;
      z2.noalias() += C.inv_JI * bn;
    }
    bd.noalias() -= P * z1;
    if (nJ > 0) bd.noalias() -= Cnt.transpose() * z2;
  }
  // The robot's unknowns are its elements' (in mesh order), C, and the augmentation row.
  const bool keyed = fast_.iterative && static_cast<int>(keys.size()) == e1 - e0 &&
                     N - nS == (e1 - e0) + (c >= nS ? 1 : 0);
  // This step's record (with a body key per element): paired with the earlier ones, then kept.
  StepRecord now = keyed ? Record(combined_, layout, e0, e1, nS, nd, keys) : StepRecord{};
  Eigen::VectorXd y;
  bool solved = false;
  if (keyed && factors_ && !refactor_) {
    // S y = D y - P (K Mom y + T1_I Bn y) - Cn (V1_J Mom y + inv_JI Bn y), never formed.
    Eigen::VectorXd m(rBg), n1(nI), t1(rCg), t2(nJ);
    // The products by Gemv (gemv.h), not Eigen: four-wide vectors where the processor has them.
    auto apply = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) {
      Gemv(Mom, v, 1.0, m, false);
      Gemv(C.K, m, 1.0, t1, false);
      if (nI > 0) {
        GemvTransposed(Bnt, v, 1.0, n1, false);
        Gemv(C.T1_I, n1, 1.0, t1, true);
      }
      GemvTransposed(Dt, v, 1.0, out, false);
      Gemv(P, t1, -1.0, out, true);
      if (nJ > 0) {
        Gemv(C.V1_J, m, 1.0, t2, false);
        if (nI > 0) Gemv(C.inv_JI, n1, 1.0, t2, true);
        GemvTransposed(Cnt, t2, -1.0, out, true);
      }
    };
    // M^-1, block triangular on the unknowns this step shares with the factored one (s) and
    // those it does not (f: elements new near the joints, ~18 in the default run): the new
    // ones first by their own block of D, z_f = D_ff^-1 v_f, then the factored step's inverse
    // on the shared ones with z_f's coupling taken out, z_s = S_old^-1 (v_s - D_sf z_f).
    // (The diagonal of D alone on the new ones took 11.1 iterations a step in the default run,
    // this 8.3: docs/bem.md, "Later steps on an earlier step's factors".)
    const std::vector<int> pair = PairUnknowns(*factors_, now, nd, aug);
    std::vector<int> fresh;
    for (int i = 0; i < nd; ++i)
      if (pair[i] < 0) fresh.push_back(i);
    const int nf = static_cast<int>(fresh.size());
    Eigen::MatrixXd Dff(nf, nf), Dsf(nd, nf);  // D(f, f) and D(:, f), from D's transpose
    for (int a = 0; a < nf; ++a) {
      for (int b = 0; b < nf; ++b) Dff(a, b) = Dt(fresh[b], fresh[a]);
      Dsf.col(a) = Dt.row(fresh[a]).transpose();
    }
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu_fresh =
        nf > 0 ? Eigen::PartialPivLU<Eigen::MatrixXd>(Dff) : Eigen::PartialPivLU<Eigen::MatrixXd>();
    Eigen::VectorXf old(factors_->size), sol(factors_->size);
    Eigen::VectorXd vf(nf), zf(nf);
    auto precondition = [&](Eigen::VectorXd& v) {
      if (nf > 0) {
        for (int a = 0; a < nf; ++a) vf(a) = v(fresh[a]);
        zf = lu_fresh.solve(vf);
        Gemv(Dsf, zf, -1.0, v, true);  // (its entries on f are not read below)
      }
      old.setZero();
      for (int i = 0; i < nd; ++i)
        if (pair[i] >= 0) old(pair[i]) = static_cast<float>(v(i));
      Gemv(factors_->inverse, old, 1.0f, sol, false);
      for (int i = 0; i < nd; ++i)
        if (pair[i] >= 0) v(i) = sol(pair[i]);
      for (int a = 0; a < nf; ++a) v(fresh[a]) = zf(a);
    };
    // From the previous step's solution, on the unknowns it shares with this one; the others
    // from their neighbours'.
    y = Eigen::VectorXd::Zero(nd);
    const StepRecord& last = previous_ ? *previous_ : *factors_;
    const std::vector<int> guess =
        &last == factors_.get() ? pair : PairUnknowns(last, now, nd, aug);
    for (int i = 0; i < nd; ++i)
      if (guess[i] >= 0) y(i) = last.y(guess[i]);
    FillFromNeighbours(now, guess, y);
    // One cycle of the shared GMRES (efish/core/gmres.h), no restart.
    const GmresResult gmres =
        GmresCycle(apply, precondition, bd, fast_.gmres_tolerance, fast_.gmres_max_iterations, y);
    const int it = gmres.converged ? gmres.iterations : -1;
    if (it >= 0) {
      solved = true;
      ++stats_.iterated;
      stats_.iterations += it;
      refactor_ = it > fast_.refactor_after;  // the factors have aged: form them afresh next
    } else {
      ++stats_.gmres_misses;
    }
  }
  if (!solved) {
    // S = D - P (K Mom + T1_I Bn) - Cn (V1_J Mom + inv_JI Bn), then its LU (dense.h).
    Eigen::MatrixXd Y1(rCg, nd), Y2(nJ, nd);
    dense::Gemm(rCg, nd, rBg, 1.0, C.K.data(), rCg, false, Mom.data(), rBg, false, Y1.data(), rCg,
                false);
    dense::Gemm(nJ, nd, rBg, 1.0, C.V1_J.data(), nJ, false, Mom.data(), rBg, false, Y2.data(), nJ,
                false);
    if (nI > 0) {
      dense::Gemm(rCg, nd, nI, 1.0, C.T1_I.data(), rCg, false, Bnt.data(), nd, true, Y1.data(), rCg,
                  true);
      dense::Gemm(nJ, nd, nI, 1.0, C.inv_JI.data(), nJ, false, Bnt.data(), nd, true, Y2.data(), nJ,
                  true);
    }
    Eigen::MatrixXd S = Dt.transpose();
    dense::Gemm(nd, nd, rCg, -1.0, P.data(), nd, false, Y1.data(), rCg, false, S.data(), nd, true);
    if (nJ > 0) {
      dense::Gemm(nd, nd, nJ, -1.0, Cnt.data(), nJ, true, Y2.data(), nJ, false, S.data(), nd, true);
    }
    y.resize(nd);
    Eigen::MatrixXf inverse(keyed ? nd : 0, keyed ? nd : 0);
    dense::LuSolve(nd, S.data(), bd.data(), y.data(), keyed ? inverse.data() : nullptr);
    ++stats_.factored;
    refactor_ = false;
    factors_.reset();
    if (keyed) {
      now.y = y;
      factors_ = std::make_unique<StepRecord>(std::move(now));
      factors_->inverse = std::move(inverse);
    }
    previous_.reset();
  } else {
    now.y = y;
    previous_ = std::make_unique<StepRecord>(std::move(now));
  }

  // Back to the scene: x_S = A^-1 (b_static + Phi' (mrhs - Mom y) + [bn - Bn y on the near rows]).
  // The products by Gemv, A^-1's near columns read in place (the scene's values only: the
  // robot's, and so its currents, are y).
  Eigen::VectorXd mr = mrhs, xs = xb_;
  Gemv(Mom, y, -1.0, mr, true);
  Gemv(C.V1, mr, 1.0, xs, true);
  if (nI > 0) {
    Eigen::VectorXd r = bn;
    GemvTransposed(Bnt, y, -1.0, r, true);
    const Eigen::MatrixXd& inv = reuse_.scene_inverse();
    for (int k = 0; k < nI; ++k)
      Gemv(inv.col(C.I[k]).data(), nS, 1, nS, &r(k), 1.0, xs.data(), true);
  }
  Eigen::VectorXd x(N);
  x.head(nS) = xs;
  x.tail(N - nS) = y.head(N - nS);
  if (!x.allFinite()) throw InternalError("FastStepSolver: non-finite solution");
  return Unpack(combined_, layout, x, ls);
}

}  // namespace efish::bem
