#include "efish/bem/step_solver.h"

#include <gtest/gtest.h>

#include <cmath>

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

void ExpectMatchesDense(StepSolver& solver, const Mesh& robot) {
  const Solution fast = solver.Solve(robot);
  SolveOptions opt;
  opt.log_scale = solver.log_scale();
  const Solution ref = SolveDense(solver.combined(), opt);
  const auto If = ElectrodeCurrents(solver.combined(), fast, 0.04, 0.0165);
  const auto Ir = ElectrodeCurrents(solver.combined(), ref, 0.04, 0.0165);
  ASSERT_EQ(If.size(), 2u);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(If[i] / Ir[i], 1.0, 1e-10) << i;
  EXPECT_LT((fast.q - ref.q).cwiseAbs().maxCoeff(), 1e-10 * ref.q.cwiseAbs().maxCoeff());
  EXPECT_LT((fast.phi - ref.phi).cwiseAbs().maxCoeff(), 1e-10 * ref.phi.cwiseAbs().maxCoeff());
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

}  // namespace
}  // namespace efish::bem
