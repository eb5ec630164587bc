#include "fast_centres.h"

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <system_error>

#include "dense.h"
#include "efish/core/threads.h"
#include "fast_expansions.h"
#include "pair_scatter.h"
#include "rows.h"

namespace efish::bem {

namespace detail {

void ColumnBlockedProduct(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::MatrixXd& out,
                          const std::atomic<bool>* cancel) {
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

}  // namespace detail

using namespace detail;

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

}  // namespace efish::bem
