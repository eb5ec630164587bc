#include "robot_reuse.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "efish/core/error.h"
#include "pair_scatter.h"
#include "rows.h"

namespace efish::bem::detail {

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

}  // namespace

__attribute__((target_clones("avx512f", "avx2", "default"))) double ScatterOnRobotColumns(
    const SelfKernels& rc, const double* G, const double* H, int self, double* out, double rhs,
    bool assign) {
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

}  // namespace efish::bem::detail
