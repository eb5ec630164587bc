#include "efish/bem/fast_step.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "dense.h"
#include "efish/bem/kernels.h"
#include "efish/core/error.h"
#include "efish/core/gmres.h"
#include "element_table.h"
#include "fast_centres.h"
#include "fast_expansions.h"
#include "gemv.h"
#include "pair_scatter.h"
#include "robot_reuse.h"
#include "rows.h"

namespace efish::bem {

using namespace detail;

// The scene's factorisation, like every product of the fast step, on the caller's thread alone
// (core/threads.h): the step's numbers do not depend on the thread count.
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

Solution FastStepSolver::Solve(const Mesh& robot, std::span<const BodyKey> keys,
                               const CoresFree& cores_free) {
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
  const Layout layout = LayoutOf(combined_);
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
  Solution s = SolveExpanded(C, layout, keys, cores_free);
  PrepareAhead(node, mid, layout);
  return s;
}

Solution FastStepSolver::SolveExpanded(const Centre& C, const Layout& layout,
                                       std::span<const BodyKey> keys, const CoresFree& cores_free) {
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
  // thread alone: the caller may use the other cores meanwhile (core/threads.h).
  if (cores_free) cores_free();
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
