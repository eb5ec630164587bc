#include "efish/bem/solver.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "efish/bem/kernels.h"
#include "efish/core/error.h"
#include "element_table.h"
#include "kernel_log.h"
#include "pair_scatter.h"
#include "rows.h"

namespace efish::bem {

namespace {

// Puts a value into a block if (row, col) falls inside it.
struct Writer {
  Block& blk;
  int Row(int row) const { return blk.row_map ? blk.row_map[row] : row - blk.row0; }
  int Col(int col) const { return blk.col_map ? blk.col_map[col] : col - blk.col0; }
  void Add(int row, int col, double v) {
    const int r = Row(row), c = Col(col);
    if (blk.transposed) {
      if (r >= 0 && r < blk.A.cols() && c >= 0 && c < blk.A.rows()) blk.A(c, r) += v;
    } else if (r >= 0 && r < blk.A.rows() && c >= 0 && c < blk.A.cols()) {
      blk.A(r, c) += v;
    }
  }
  void Rhs(int row, double v) {
    const int r = Row(row);
    if (r >= 0 && r < blk.b.size()) blk.b(r) += v;
  }
};

// atan2(cross(ra, rb), ra . rb): for |t| = |cross / dot| < 1/8 (an element seen from more than
// ~8 of its lengths) the odd series of atan(t) to t^15, whose remainder t^17 / 17 < 2e-16 t, else
// atan2 itself.
double SubtendedAngleSeries(const Vec2& ra, const Vec2& rb) {
  const double cr = Cross2(ra, rb), dt = ra.dot(rb);
  if (dt > 0.0 && 8.0 * std::abs(cr) < dt) {
    const double t = cr / dt, t2 = t * t;
    const double p = 1.0 / 13 - t2 / 15;
    const double q = 1.0 / 9 - t2 * (1.0 / 11 - t2 * p);
    return t * (1.0 - t2 * (1.0 / 3 - t2 * (1.0 / 5 - t2 * (1.0 / 7 - t2 * q))));
  }
  return std::atan2(cr, dt);
}

}  // namespace

Layout LayoutOf(const Mesh& mesh) {
  return bem_base::LayoutOf(mesh.elements, mesh.boundaries,
                            bem_base::ConstantRule{.bounded = false, .unbounded = true});
}

double LogScaleOf(const Mesh& mesh) {
  return std::log(mesh.Diameter());
}

void KernelRow(const Mesh& mesh, int l, int m0, int m1, double log_scale, double* G, double* H,
               KernelPath path) {
  const Vec2 x = mesh.elements[l].Midpoint();
  if (path == KernelPath::kReference) {
    for (int m = m0; m < m1; ++m) {
      const Element& e = mesh.elements[m];
      const Layers k = StraightLayers(x, e.a, e.b, log_scale, l == m);
      G[m - m0] = k.single;
      H[m - m0] = k.dbl;
    }
    return;
  }
  // Fast path: the distance logarithm and the polar angle of each end point seen from x are
  // shared by the two elements that meet there (boundaries are closed chains), so a row costs
  // one log and one atan2 per vertex instead of two logs and three atan2 per element.
  // kAngleSeries: no vertex angles; each element's angle from its own end points instead.
  const bool element_angles = path == KernelPath::kAngleSeries;
  thread_local std::vector<double> lr2, ang;
  const int n = m1 - m0;
  lr2.resize(n + 1);
  ang.resize(n + 1);
  for (int m = m0; m < m1; ++m) {
    const Vec2 d = mesh.elements[m].a - x;
    lr2[m - m0] = element_angles ? KernelLog(d.squaredNorm()) : std::log(d.squaredNorm());
    if (!element_angles) ang[m - m0] = std::atan2(d.y(), d.x());
  }
  constexpr double kInv2Pi = 0.5 / kPi;
  for (int m = m0; m < m1; ++m) {
    const Element& e = mesh.elements[m];
    const Boundary& b = mesh.boundaries[e.boundary];
    // The element starting where this one ends: the next one on its closed boundary.
    const int next = m + 1 < b.first + b.count ? m + 1 : b.first;
    double lr2_b, theta;  // theta: the signed angle subtended, in (-pi, pi]
    const bool shared = next >= m0 && next < m1 && mesh.elements[next].a == e.b;
    if (shared) {
      lr2_b = lr2[next - m0];
    } else {
      const double rb2 = (e.b - x).squaredNorm();
      lr2_b = element_angles ? KernelLog(rb2) : std::log(rb2);
    }
    if (element_angles) {
      theta = SubtendedAngleSeries(e.a - x, e.b - x);
    } else {
      const Vec2 d = e.b - x;
      const double ang_b = shared ? ang[next - m0] : std::atan2(d.y(), d.x());
      theta = ang_b - ang[m - m0];
      if (theta > kPi) theta -= 2 * kPi;
      if (theta <= -kPi) theta += 2 * kPi;
    }
    const Vec2 ab = e.b - e.a;
    const double len = ab.norm();
    const Vec2 t = ab / len;
    const Vec2 rel = x - e.a;
    const double u = rel.dot(t);
    const double eta = std::abs(Cross2(t, rel));
    const bool self = l == m;
    // int ln(ell/r) = -[xi ln rho - xi + eta atan(xi/eta)] + L ln ell between xi = -u, L - u;
    // the atan terms sum to eta |theta|.
    const double prim = 0.5 * ((len - u) * lr2_b + u * lr2[m - m0]) - len * (log_scale + 1.0) +
                        (self ? 0.0 : eta * std::abs(theta));
    G[m - m0] = -kInv2Pi * prim;
    H[m - m0] = self ? 0.0 : -kInv2Pi * theta;
  }
}

void ElementTable::Assign(const Mesh& mesh, int e0, int e1, double log_scale) {
  const int n = e1 - e0;
  for (std::vector<double>* v : {&ax, &ay, &bx, &by, &mx, &my, &tx, &ty, &len, &len_ls}) {
    v->resize(n);
  }
  chained.resize(n);
  for (int k = 0; k < n; ++k) {
    const Element& e = mesh.elements[e0 + k];
    const Vec2 mid = e.Midpoint(), ab = e.b - e.a;
    const double L = ab.norm();
    const Vec2 t = ab / L;  // as KernelRow computes them
    ax[k] = e.a.x();
    ay[k] = e.a.y();
    bx[k] = e.b.x();
    by[k] = e.b.y();
    mx[k] = mid.x();
    my[k] = mid.y();
    tx[k] = t.x();
    ty[k] = t.y();
    len[k] = L;
    len_ls[k] = L * (log_scale + 1.0);
    chained[k] = k + 1 < n && mesh.elements[e0 + k + 1].a == e.b;
  }
}

// KernelRow's kAngleSeries loop on the table, in three passes so that the compiler can run
// the second on vectors: the ends' logarithms (a shared end's is the same number whichever
// element computes it, so element m reads its end b from element m + 1's end a); then every
// pair with the angle by its series and the end b's logarithm from the next element; then,
// one by one, the pairs where either does not hold (a near element, an end not chained, the
// element itself), recomputed as KernelRow does.
__attribute__((target_clones("avx512f", "avx2", "default"))) void SeriesRow(
    const ElementTable& t, double x, double y, int self, int m0, int m1, double* G, double* H) {
  if (m1 <= m0) return;
  const int n = m1 - m0;
  thread_local std::vector<double> lr2;
  // 1 for the pairs the angle's series does not cover (a double, so that the loop stays on vectors)
  thread_local std::vector<double> redo_buffer;
  lr2.resize(n + 1);
  redo_buffer.resize(n);
  double* redo = redo_buffer.data();
  const double* ax = t.ax.data() + m0;
  const double* ay = t.ay.data() + m0;
  const double* bx = t.bx.data() + m0;
  const double* by = t.by.data() + m0;
  const double* tx = t.tx.data() + m0;
  const double* ty = t.ty.data() + m0;
  const double* len = t.len.data() + m0;
  const double* len_ls = t.len_ls.data() + m0;
  double* lr = lr2.data();
  int uncovered = 0;  // squared distances KernelLogNormal does not cover (zero, say)
#pragma omp simd reduction(+ : uncovered)
  for (int k = 0; k < n; ++k) {
    const double dx = ax[k] - x, dy = ay[k] - y, r2 = dx * dx + dy * dy;
    lr[k] = KernelLogNormal(r2);
    uncovered += !IsLogNormal(r2);
  }
  if (uncovered) {
    for (int k = 0; k < n; ++k) {
      const double dx = ax[k] - x, dy = ay[k] - y;
      lr[k] = KernelLog(dx * dx + dy * dy);
    }
  }
  {
    const double dx = bx[n - 1] - x, dy = by[n - 1] - y;
    lr[n] = KernelLog(dx * dx + dy * dy);
  }
  constexpr double kInv2Pi = 0.5 / kPi;
#pragma omp simd
  for (int k = 0; k < n; ++k) {
    const double rax = ax[k] - x, ray = ay[k] - y;
    const double rbx = bx[k] - x, rby = by[k] - y;
    const double cr = rax * rby - ray * rbx, dt = rax * rbx + ray * rby;
    const bool covered = (dt > 0.0) & (8.0 * std::abs(cr) < dt);  // no branch: vectors
    redo[k] = covered ? 0.0 : 1.0;
    const double q = cr / dt, q2 = q * q;  // SubtendedAngleSeries' series
    const double p7 = 1.0 / 13 - q2 / 15;
    const double p5 = 1.0 / 9 - q2 * (1.0 / 11 - q2 * p7);
    const double theta = q * (1.0 - q2 * (1.0 / 3 - q2 * (1.0 / 5 - q2 * (1.0 / 7 - q2 * p5))));
    const double relx = x - ax[k], rely = y - ay[k];
    const double u = relx * tx[k] + rely * ty[k];
    const double eta = std::abs(tx[k] * rely - ty[k] * relx);
    const double prim =
        0.5 * ((len[k] - u) * lr[k + 1] + u * lr[k]) - len_ls[k] + eta * std::abs(theta);
    G[k] = -kInv2Pi * prim;
    H[k] = -kInv2Pi * theta;
  }
  for (int k = 0; k < n; ++k) {
    const int m = m0 + k;
    const bool chained = k + 1 == n || t.chained[m];
    if (redo[k] == 0.0 && chained && m != self) continue;
    const double rax = ax[k] - x, ray = ay[k] - y;
    const double rbx = bx[k] - x, rby = by[k] - y;
    const double lr2_b = k + 1 < n && chained ? lr[k + 1] : KernelLog(rbx * rbx + rby * rby);
    const double theta = SubtendedAngleSeries(Vec2(rax, ray), Vec2(rbx, rby));
    const double relx = x - ax[k], rely = y - ay[k];
    const double u = relx * tx[k] + rely * ty[k];
    const double eta = std::abs(tx[k] * rely - ty[k] * relx);
    const bool is_self = m == self;
    const double prim = 0.5 * ((len[k] - u) * lr2_b + u * lr[k]) - len_ls[k] +
                        (is_self ? 0.0 : eta * std::abs(theta));
    G[k] = -kInv2Pi * prim;
    H[k] = is_self ? 0.0 : -kInv2Pi * theta;
  }
}

namespace {

// Row l of the pairs (l, m), m in [m0, m1), from its kernel values G[m - m0], H[m - m0].
void ScatterRow(const Mesh& mesh, const Layout& layout, int l, int m0, int m1, const double* Grow,
                const double* Hrow, Writer& w) {
  const Element& el = mesh.elements[l];
  const int row = layout.primary[l];
  const int row_in = layout.transmission[l];  // inside BIE, if any
  for (int m = m0; m < m1; ++m) {
    const Element& em = mesh.elements[m];
    const Boundary& bm = mesh.boundaries[em.boundary];
    const double G = Grow[m - m0];
    const double jump = l == m ? 0.5 : 0.0;
    const double H = Hrow[m - m0] + jump;
    ScatterPair(
        mesh, layout, m, G, H, [&](int col, double v) { w.Add(row, col, v); },
        [&](double v) { w.Rhs(row, v); });
    if (bm.kind == BoundaryKind::kTransmission && row_in >= 0 && el.boundary == em.boundary) {
      // Inside: 1/2 phi - sum H phi + (gamma / gamma_in) sum G q = 0.
      w.Add(row_in, layout.primary[m], jump - Hrow[m - m0]);
      w.Add(row_in, layout.transmission[m], G / bm.conductivity_ratio);
    }
  }
}

}  // namespace

void AddElementPairs(const Mesh& mesh, const Layout& layout, double log_scale, int l0, int l1,
                     int m0, int m1, Block& block, KernelPath path) {
  ForEachRow(l0, l1, [&](int l) {
    thread_local std::vector<double> Grow, Hrow;
    Grow.resize(std::max(0, m1 - m0));
    Hrow.resize(std::max(0, m1 - m0));
    Writer w{block};
    KernelRow(mesh, l, m0, m1, log_scale, Grow.data(), Hrow.data(), path);
    ScatterRow(mesh, layout, l, m0, m1, Grow.data(), Hrow.data(), w);
  });
}

void AddKernelPairs(const Mesh& mesh, const Layout& layout, int l0, int l1, int m0, int m1,
                    const double* G, const double* H, std::ptrdiff_t stride, Block& block) {
  for (int l = l0; l < l1; ++l) {
    Writer w{block};
    ScatterRow(mesh, layout, l, m0, m1, G + (l - l0) * stride, H + (l - l0) * stride, w);
  }
}

void AddGlobalEntries(const Mesh& mesh, const Layout& layout, int l0, int l1, int m0, int m1,
                      Block& block) {
  Writer w{block};
  const int c = layout.constant;
  if (c >= 0) {
    for (int l = l0; l < l1; ++l) w.Add(layout.primary[l], c, -1.0);
  }
  const int outer = bem_base::OuterBoundary(mesh.boundaries);
  for (int m = m0; m < m1; ++m) {
    const Element& em = mesh.elements[m];
    const Boundary& bm = mesh.boundaries[em.boundary];
    const double L = em.Length();
    if (bm.kind == BoundaryKind::kFloating)
      w.Add(layout.floating[em.boundary], layout.primary[m], L);
    if (c < 0) continue;
    if (layout.gauge) {
      if (em.boundary == outer) w.Add(c, layout.primary[m], L);  // mean phi on the tank = 0
      continue;
    }
    switch (bm.kind) {
      case BoundaryKind::kMixed:
        if (em.bc.type == Bc::kDirichlet) {
          w.Add(c, layout.primary[m], L);
        } else {
          w.Rhs(c, -L * em.bc.value);
        }
        break;
      case BoundaryKind::kFloating:
        w.Add(c, layout.primary[m], L);
        break;
      case BoundaryKind::kTransmission:
        w.Add(c, layout.transmission[m], L);
        break;
    }
  }
}

void AddIncident(const Mesh& mesh, const Layout& layout, int l0, int l1,
                 const IncidentField& incident, Block& block) {
  if (!incident) return;
  Writer w{block};
  for (int l = l0; l < l1; ++l) w.Rhs(layout.primary[l], incident(mesh.elements[l].Midpoint()));
}

Solution Unpack(const Mesh& mesh, const Layout& layout, const Eigen::VectorXd& x,
                double log_scale) {
  Solution s;
  const int n = mesh.size();
  s.phi.resize(n);
  s.q.resize(n);
  s.log_scale = log_scale;
  s.floating_potential.assign(mesh.boundaries.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t b = 0; b < mesh.boundaries.size(); ++b) {
    if (layout.floating[b] >= 0) s.floating_potential[b] = x(layout.floating[b]);
  }
  for (int m = 0; m < n; ++m) {
    const Element& e = mesh.elements[m];
    const Boundary& b = mesh.boundaries[e.boundary];
    const double u = x(layout.primary[m]);
    switch (b.kind) {
      case BoundaryKind::kMixed:
        if (e.bc.type == Bc::kDirichlet) {
          s.phi(m) = e.bc.value;
          s.q(m) = u;
        } else {
          s.phi(m) = u;
          s.q(m) = e.bc.value;
        }
        break;
      case BoundaryKind::kFloating:
        s.phi(m) = s.floating_potential[e.boundary];
        s.q(m) = u;
        break;
      case BoundaryKind::kTransmission:
        s.phi(m) = u;
        s.q(m) = x(layout.transmission[m]);
        break;
    }
  }
  s.constant = layout.constant >= 0 ? x(layout.constant) : 0.0;
  return s;
}

Solution SolveDense(const Mesh& mesh, const SolveOptions& options) {
  if (mesh.elements.empty()) throw InputError("the BEM mesh is empty");
  if (options.incident && mesh.Bounded()) {
    throw InputError("an incident field is only meaningful in unbounded water");
  }
  const Layout layout = LayoutOf(mesh);
  const double log_scale = options.log_scale.value_or(LogScaleOf(mesh));
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(layout.size, layout.size);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(layout.size);
  Block block{A, b, 0, 0};
  const int n = mesh.size();
  AddElementPairs(mesh, layout, log_scale, 0, n, 0, n, block);
  AddGlobalEntries(mesh, layout, 0, n, 0, n, block);
  AddIncident(mesh, layout, 0, n, options.incident, block);
  const Eigen::VectorXd x = A.partialPivLu().solve(b);
  if (!x.allFinite()) throw InternalError("BEM solve produced non-finite values");
  return Unpack(mesh, layout, x, log_scale);
}

std::vector<double> ElectrodeCurrents(const Mesh& mesh, const Solution& s, double conductivity,
                                      double eta) {
  std::vector<double> I(mesh.ElectrodeCount(), 0.0);
  for (int m = 0; m < mesh.size(); ++m) {
    const int id = mesh.elements[m].bc.electrode;
    if (id >= 0) I[id] -= conductivity * eta * s.q(m) * mesh.elements[m].Length();
  }
  return I;
}

double ConservationResidual(const Mesh& mesh, const Solution& s, double conductivity, double eta) {
  double sum = 0.0;
  for (int m = 0; m < mesh.size(); ++m) sum += s.q(m) * mesh.elements[m].Length();
  return -conductivity * eta * sum;
}

FieldSample EvaluateField(const Mesh& mesh, const Solution& s, const Vec2& x,
                          const SolveOptions& options) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // Where is x? In the water, inside a body, or outside the tank.
  int inside = -1;
  for (std::size_t b = 0; b < mesh.boundaries.size(); ++b) {
    const bool in = PointInPolygon(x, mesh.BoundaryVertices(static_cast<int>(b)));
    if (mesh.boundaries[b].outer) {
      if (!in) return {kNaN, {kNaN, kNaN}};
    } else if (in) {
      inside = static_cast<int>(b);
    }
  }
  if (inside >= 0) {
    const Boundary& b = mesh.boundaries[inside];
    if (b.kind == BoundaryKind::kFloating) return {s.floating_potential[inside], Vec2::Zero()};
    if (b.kind == BoundaryKind::kMixed) return {kNaN, {kNaN, kNaN}};
    // Inside a conductive body: phi = sum (H phi - (gamma/gamma_in) G q) over its own elements.
    double phi = 0.0;
    Vec2 grad = Vec2::Zero();
    for (int m = b.first; m < b.first + b.count; ++m) {
      const Element& e = mesh.elements[m];
      const Layers k = StraightLayers(x, e.a, e.b, s.log_scale, false);
      const LayerGradients g = StraightLayerGradients(x, e.a, e.b);
      const double qin = s.q(m) / b.conductivity_ratio;
      phi += k.dbl * s.phi(m) - k.single * qin;
      grad += g.dbl * s.phi(m) - g.single * qin;
    }
    return {phi, -grad};
  }
  double phi = s.constant;
  Vec2 grad = Vec2::Zero();
  if (options.incident) {
    phi += options.incident(x);
    const double h = 1e-6 * (1.0 + x.norm());
    grad += Vec2(options.incident(x + Vec2(h, 0)) - options.incident(x - Vec2(h, 0)),
                 options.incident(x + Vec2(0, h)) - options.incident(x - Vec2(0, h))) /
            (2 * h);
  }
  for (int m = 0; m < mesh.size(); ++m) {
    const Element& e = mesh.elements[m];
    const Layers k = StraightLayers(x, e.a, e.b, s.log_scale, false);
    const LayerGradients g = StraightLayerGradients(x, e.a, e.b);
    phi += k.single * s.q(m) - k.dbl * s.phi(m);
    grad += g.single * s.q(m) - g.dbl * s.phi(m);
  }
  return {phi, -grad};
}

}  // namespace efish::bem
