#include "efish/bem/step_solver.h"

#include "efish/bem/fast_step.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <span>
#include <vector>

#include "efish/core/error.h"

namespace efish::bem {
namespace {

ElementBc Insulating() {
  return {Bc::kNeumann, 0.0, -1};
}

// A small elongated body with electrodes at both ends, like a rigid robot.
Mesh Body(const Pose2& pose) {
  TaggedPolygon p;
  const int n = 24;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * kPi * i / n;
    p.vertices.push_back(pose.Apply(Vec2(0.15 * std::cos(t), 0.02 * std::sin(t))));
    p.tags.push_back(i == 0 || i == n - 1 ? 1 : (i == n / 2 || i == n / 2 - 1) ? 2 : 0);
  }
  Mesh m;
  AddPolygon(
      m, p, false,
      [](int tag) {
        if (tag == 1) return ElementBc{Bc::kDirichlet, -5.0, 0};
        if (tag == 2) return ElementBc{Bc::kDirichlet, 5.0, 1};
        return Insulating();
      },
      Meshing{0.008, Grading::kAlgebraic}, "robot");
  return m;
}

Mesh Scene(bool tank, int objects) {
  Mesh m;
  if (tank) {
    TaggedPolygon t{{{-1, -0.7}, {1, -0.7}, {1, 0.7}, {-1, 0.7}}, {0, 0, 0, 0}, {}};
    AddPolygon(
        m, t, true, [](int) { return Insulating(); }, Meshing{0.05}, "tank");
  }
  if (objects > 0) {
    AddCircle(
        m, Vec2(0.3, 0.25), 0.06, 40, false, [](const Vec2&) { return Insulating(); }, "A");
  }
  if (objects > 1) {
    AddCircle(
        m, Vec2(-0.4, -0.3), 0.05, 32, false, [](const Vec2&) { return Insulating(); }, "B",
        BoundaryKind::kFloating);
  }
  if (objects > 2) {
    AddCircle(
        m, Vec2(0.5, -0.35), 0.05, 32, false, [](const Vec2&) { return Insulating(); }, "C",
        BoundaryKind::kTransmission, 4.0);
  }
  return m;
}

// Solves with `solver` and with the dense reference on the same combined mesh and kernel scale;
// returns the largest relative difference of the electrode currents (and checks q and phi).
template <class Solver>
double ExpectSolvedMatchesDense(Solver& solver, const Solution& fast, double tol) {
  SolveOptions opt;
  opt.log_scale = solver.log_scale();
  const Solution ref = SolveDense(solver.combined(), opt);
  const auto If = ElectrodeCurrents(solver.combined(), fast, 0.04, 0.0165);
  const auto Ir = ElectrodeCurrents(solver.combined(), ref, 0.04, 0.0165);
  EXPECT_EQ(If.size(), Ir.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < If.size(); ++i) {
    if (Ir[i] == 0.0) continue;
    worst = std::max(worst, std::abs(If[i] / Ir[i] - 1.0));
    EXPECT_NEAR(If[i] / Ir[i], 1.0, tol) << i;
  }
  EXPECT_LT((fast.q - ref.q).cwiseAbs().maxCoeff(), tol * ref.q.cwiseAbs().maxCoeff());
  EXPECT_LT((fast.phi - ref.phi).cwiseAbs().maxCoeff(), tol * ref.phi.cwiseAbs().maxCoeff());
  return worst;
}
template <class Solver>
double ExpectMatchesDense(Solver& solver, const Mesh& robot, double tol = 1e-10) {
  return ExpectSolvedMatchesDense(solver, solver.Solve(robot), tol);
}

TEST(StepSolver, MatchesDenseInAnInsulatingTankWithObjects) {
  for (int objects : {0, 1, 3}) {
    StepSolver solver(Scene(true, objects));
    for (double x : {-0.5, 0.0, 0.4}) {
      SCOPED_TRACE(objects);
      ExpectMatchesDense(solver, Body(Pose2{Vec2(x, 0.05 * x), 0.7 * x}));
    }
  }
}

TEST(StepSolver, MatchesDenseInUnboundedWater) {
  StepSolver with_objects(Scene(false, 3));
  ExpectMatchesDense(with_objects, Body(Pose2{Vec2(0.0, 0.0), 0.3}));
  StepSolver empty(Mesh{});
  ExpectMatchesDense(empty, Body(Pose2{Vec2(0.2, -0.1), -0.4}));
}

TEST(StepSolver, RobotSizeMayChange) {
  StepSolver solver(Scene(true, 1));
  ExpectMatchesDense(solver, Body(Pose2{Vec2(0.0, 0.0), 0.0}));
  Mesh bigger = Body(Pose2{Vec2(0.1, 0.0), 0.2});
  Append(bigger, Body(Pose2{Vec2(-0.3, 0.3), 0.0}));  // two bodies: more elements
  ExpectMatchesDense(solver, bigger);
}

// ---- the fast step: the same contract, through the expansions -------------------------------

// A body that swims past the right wall (its nose 2 cm from it at the closest) and past object
// A (2 cm from its skin), with a few shapes on the way; the poses include the centre of the tank.
std::vector<Pose2> PassPoses() {
  return {Pose2{Vec2(0.0, 0.0), 0.0},   Pose2{Vec2(0.6, 0.1), 0.3}, Pose2{Vec2(0.83, 0.0), 0.0},
          Pose2{Vec2(0.8, -0.4), -1.2}, Pose2{Vec2(0.3, 0.1), 0.0}, Pose2{Vec2(0.07, 0.25), 0.0},
          Pose2{Vec2(-0.8, -0.6), 0.2}};
}

TEST(FastStepSolver, MatchesDenseInAnInsulatingTankWithObjectsNearWallsAndObjects) {
  for (int objects : {0, 1, 3}) {
    SCOPED_TRACE(objects);
    FastStepSolver solver(Scene(true, objects));
    int near = 0;
    for (const Pose2& pose : PassPoses()) {
      ExpectMatchesDense(solver, Body(pose), 1e-9);
      near = std::max(near, solver.stats().near_elements);
    }
    EXPECT_EQ(solver.stats().fallbacks, 0);
    EXPECT_EQ(solver.stats().steps, static_cast<long>(PassPoses().size()));
    EXPECT_GT(near, 0);  // some poses had scene elements coupled exactly
    EXPECT_GT(solver.stats().centres, 1);
  }
}

TEST(FastStepSolver, MatchesDenseInUnboundedWater) {
  // Unbounded water with electrodes: the potential at infinity is an unknown (a global row).
  FastStepSolver with_objects(Scene(false, 3));
  ExpectMatchesDense(with_objects, Body(Pose2{Vec2(0.0, 0.0), 0.3}), 1e-9);
  ExpectMatchesDense(with_objects, Body(Pose2{Vec2(0.3, 0.1), 0.0}), 1e-9);
  EXPECT_EQ(with_objects.stats().fallbacks, 0);
}

TEST(FastStepSolver, MatchesDenseWithAGaugedTank) {
  // No Dirichlet element anywhere: the tank's mean potential is gauged (another global row).
  TaggedPolygon p;
  for (int i = 0; i < 24; ++i) {
    const double t = 2 * kPi * i / 24;
    p.vertices.push_back(Vec2(0.2 + 0.15 * std::cos(t), -0.1 + 0.02 * std::sin(t)));
    p.tags.push_back(i == 0 ? 1 : i == 12 ? 2 : 0);
  }
  Mesh robot;
  AddPolygon(
      robot, p, false,
      [](int tag) {
        if (tag == 1) return ElementBc{Bc::kNeumann, 2.0, 0};
        if (tag == 2) return ElementBc{Bc::kNeumann, -2.0, 1};
        return Insulating();
      },
      Meshing{0.008}, "robot");
  FastStepSolver solver(Scene(true, 1));
  const Solution fast = solver.Solve(robot);
  SolveOptions opt;
  opt.log_scale = solver.log_scale();
  const Solution ref = SolveDense(solver.combined(), opt);
  EXPECT_EQ(solver.stats().steps, 1);
  EXPECT_LT((fast.phi - ref.phi).cwiseAbs().maxCoeff(), 1e-9 * ref.phi.cwiseAbs().maxCoeff());
}

TEST(FastStepSolver, ARobotOutsideItsDiscGoesToTheReusePath) {
  FastStepSolver solver(Scene(true, 1));
  ExpectMatchesDense(solver, Body(Pose2{Vec2(0.0, 0.0), 0.0}));
  Mesh bigger = Body(Pose2{Vec2(0.1, 0.0), 0.2});
  Append(bigger, Body(Pose2{Vec2(-0.3, 0.3), 0.0}));  // two bodies: wider than the disc
  ExpectMatchesDense(solver, bigger);
  EXPECT_EQ(solver.stats().steps, 1);
  EXPECT_EQ(solver.stats().fallbacks, 1);
}

// The caller's cores_free (core/threads.h) is called once by each step solved by the expansions,
// before its GMRES or factorization, and never by the reuse path (which shares its products to
// the end) nor without a function.
TEST(FastStepSolver, CallsCoresFreeOnceAStepWhenItGoesOnAlone) {
  FastStepSolver solver(Scene(true, 1));
  int calls = 0;
  const CoresFree count = [&calls] { ++calls; };
  solver.Solve(Body(Pose2{Vec2(0.0, 0.0), 0.0}), {}, count);
  EXPECT_EQ(calls, 1);
  solver.Solve(Body(Pose2{Vec2(0.01, 0.0), 0.02}), {}, count);
  EXPECT_EQ(calls, 2);
  solver.Solve(Body(Pose2{Vec2(0.02, 0.0), 0.04}));  // no function: nothing to call
  EXPECT_EQ(calls, 2);
  Mesh bigger = Body(Pose2{Vec2(0.1, 0.0), 0.2});
  Append(bigger, Body(Pose2{Vec2(-0.3, 0.3), 0.0}));  // wider than the disc: the reuse path
  solver.Solve(bigger, {}, count);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(solver.stats().steps, 3);
  EXPECT_EQ(solver.stats().fallbacks, 1);
}

TEST(FastStepSolver, CoarseExpansionsAreVisiblyOff) {
  // The expansions are really used: truncated early, the currents move well past round-off.
  FastStepOptions coarse;
  coarse.tolerance = 1e-2;
  FastStepSolver solver(Scene(true, 1), {}, coarse);
  const Solution fast = solver.Solve(Body(Pose2{Vec2(0.6, 0.1), 0.3}));
  SolveOptions opt;
  opt.log_scale = solver.log_scale();
  const Solution ref = SolveDense(solver.combined(), opt);
  const auto If = ElectrodeCurrents(solver.combined(), fast, 0.04, 0.0165);
  const auto Ir = ElectrodeCurrents(solver.combined(), ref, 0.04, 0.0165);
  EXPECT_GT(std::abs(If[0] / Ir[0] - 1.0), 1e-7);
  EXPECT_EQ(solver.stats().steps, 1);
}

TEST(FastStepSolver, RefusesOptionsOutsideTheirRange) {
  FastStepOptions o;
  o.ratio = 1.0;
  EXPECT_THROW(FastStepSolver(Scene(true, 0), {}, o), InputError);
  o = {};
  o.tolerance = 0.0;
  EXPECT_THROW(FastStepSolver(Scene(true, 0), {}, o), InputError);
  o = {};
  o.gmres_tolerance = 0.0;
  EXPECT_THROW(FastStepSolver(Scene(true, 0), {}, o), InputError);
  o = {};
  o.gmres_max_iterations = 0;
  EXPECT_THROW(FastStepSolver(Scene(true, 0), {}, o), InputError);
}

// ---- later steps on an earlier step's factors (GMRES) ---------------------------------------

// The rigid body swimming in 1.5 cm steps past object A and toward the right wall (its nose
// 4 cm from it at the end), turning slowly; keys: each element's midpoint and ends in the body
// frame.
struct Swim {
  std::vector<Mesh> robots;
  std::vector<std::vector<BodyKey>> keys;
};
Swim SwimToTheWall() {
  Swim s;
  for (int k = 0; k < 40; ++k) {
    const Pose2 pose{Vec2(0.21 + 0.015 * k, 0.1 + 0.002 * k), 0.004 * k};
    s.robots.push_back(Body(pose));
    std::vector<BodyKey>& keys = s.keys.emplace_back();
    const Mat2 back = pose.Rotation().transpose();
    for (const Element& e : s.robots.back().elements) {
      keys.push_back({0, back * (e.Midpoint() - pose.position), true, back * (e.a - pose.position),
                      back * (e.b - pose.position)});
    }
  }
  return s;
}

TEST(FastStepSolver, LaterStepsReuseEarlierFactorsAndMatchDense) {
  const Swim swim = SwimToTheWall();
  for (int objects : {1, 3}) {
    SCOPED_TRACE(objects);
    FastStepSolver solver(Scene(true, objects));
    for (std::size_t k = 0; k < swim.robots.size(); ++k) {
      SCOPED_TRACE(k);
      ExpectSolvedMatchesDense(solver, solver.Solve(swim.robots[k], swim.keys[k]), 1e-9);
    }
    const FastStepStats& st = solver.stats();
    EXPECT_EQ(st.fallbacks, 0);
    EXPECT_EQ(st.factored + st.iterated, 40);
    EXPECT_GE(st.iterated, 30);  // most steps on an earlier step's factors
    EXPECT_LE(st.iterations, st.iterated * FastStepOptions{}.refactor_after);
    // The body is rigid: after the first step every self-block pair keeps its kernel values.
    EXPECT_EQ(st.kept_pairs, st.self_pairs / 40 * 39);
  }
}

TEST(FastStepSolver, WithoutKeysOrWithAToleranceOutOfReachEveryStepIsFactored) {
  const Swim swim = SwimToTheWall();
  FastStepSolver plain(Scene(true, 1));
  FastStepOptions o;
  o.gmres_tolerance = 1e-20;  // below round-off: every GMRES attempt misses
  FastStepSolver strict(Scene(true, 1), {}, o);
  for (std::size_t k = 0; k < 6; ++k) {
    ExpectSolvedMatchesDense(plain, plain.Solve(swim.robots[k]), 1e-9);
    ExpectSolvedMatchesDense(strict, strict.Solve(swim.robots[k], swim.keys[k]), 1e-9);
  }
  EXPECT_EQ(plain.stats().factored, 6);
  EXPECT_EQ(plain.stats().iterated, 0);
  EXPECT_EQ(strict.stats().factored, 6);
  EXPECT_EQ(strict.stats().gmres_misses, 5);  // all but the first, which had no factors yet
  EXPECT_THROW(plain.Solve(swim.robots[0], std::span(swim.keys[0]).first(3)), InternalError);
}

// With a team of two, the centres the body swims into are prepared ahead by a background thread;
// they are the centres a step would have made on arriving: the same solutions to the last bit
// as a team of one (which prepares none ahead), whether each step waits for the background
// thread (FinishAhead: every centre it started is taken) or not (the steps take what is ready
// and make the rest themselves).
TEST(FastStepSolver, CentresPreparedAheadGiveTheSameBits) {
  const Swim swim = SwimToTheWall();
  const int team = omp_get_max_threads();
  std::vector<std::vector<Solution>> runs;
  std::vector<FastStepStats> stats;
  for (const auto& [threads, wait] : {std::pair{1, false}, {2, true}, {2, false}}) {
    omp_set_num_threads(threads);
    FastStepSolver solver(Scene(true, 1));
    std::vector<Solution>& run = runs.emplace_back();
    for (std::size_t k = 0; k < swim.robots.size(); ++k) {
      run.push_back(solver.Solve(swim.robots[k], swim.keys[k]));
      if (wait) solver.FinishAhead();
    }
    stats.push_back(solver.stats());
  }
  omp_set_num_threads(team);
  EXPECT_EQ(stats[0].centres_ahead, 0);
  EXPECT_GE(stats[0].centres, 4);        // the swim crosses several cells of the grid
  EXPECT_GE(stats[1].centres_ahead, 3);  // of which most were prepared ahead
  std::printf("centres %ld / %ld / %ld, prepared ahead %ld / %ld\n", stats[0].centres,
              stats[1].centres, stats[2].centres, stats[1].centres_ahead, stats[2].centres_ahead);
  for (std::size_t r = 1; r < runs.size(); ++r) {
    for (std::size_t k = 0; k < swim.robots.size(); ++k) {
      ASSERT_EQ(runs[r][k].q.size(), runs[0][k].q.size());
      EXPECT_TRUE(runs[r][k].q == runs[0][k].q && runs[r][k].phi == runs[0][k].phi)
          << "run " << r << " step " << k;
    }
  }
}

}  // namespace
}  // namespace efish::bem
