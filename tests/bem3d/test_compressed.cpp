// The compressed solve (docs/bem3d.md "The compressed solve") against the dense one it
// approximates: the product by the system matrix, the currents, the boundary kinds, the options;
// the compressed step of a moving robot against a fresh dense solve at every step.
#include "efish/bem3d/compressed.h"
#include "efish/bem3d/compressed_step.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "efish/bem3d/meshes.h"
#include "efish/core/error.h"

namespace efish::bem3d {
namespace {

constexpr double kGamma = 0.04;

// A closed insulating tank graded toward a two-electrode "robot", with a floating conductor and
// a body of three times the water's conductivity; or the same bodies in unbounded water.
Mesh Scene(bool tank, double scale) {
  Mesh mesh;
  if (tank) {
    BoxSurface box;
    box.lo = Vec3(-0.4, -0.3, 0.0);
    box.hi = Vec3(0.4, 0.3, 0.2);
    box.element_m = 0.06 * scale;
    box.focus = Vec3(0.0, 0.0, 0.1);
    box.focus_element_m = 0.02 * scale;
    AddBox(mesh, box);
  }
  RingSurface conductor = Sphere(Vec3(0.12, 0.08, 0.1), 0.03, static_cast<int>(10 / scale));
  conductor.kind = BoundaryKind::kFloating;
  AddRingSurface(mesh, conductor);
  RingSurface body = Sphere(Vec3(-0.12, -0.07, 0.1), 0.025, static_cast<int>(10 / scale));
  body.kind = BoundaryKind::kTransmission;
  body.conductivity_ratio = 3.0;
  AddRingSurface(mesh, body);
  for (int i = 0; i < 2; ++i) {
    RingSurface s = Sphere(Vec3(i ? 0.04 : -0.04, 0.0, 0.1), 0.01, static_cast<int>(8 / scale));
    const double v = i ? 5.0 : -5.0;
    s.bc = [v, i](const Vec3&, double) { return ElementBc{Bc::kDirichlet, v, i}; };
    AddRingSurface(mesh, s);
  }
  return mesh;
}

Eigen::MatrixXd DenseMatrix(const Mesh& mesh, const SolveOptions& options, Eigen::VectorXd& b) {
  const Layout L = LayoutOf(mesh, options);
  const std::vector<Facet> facets = FacetsOf(mesh);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(L.size, L.size);
  b = Eigen::VectorXd::Zero(L.size);
  Block block{A, b, 0, 0};
  AddElementPairs(mesh, L, facets, options, 0, mesh.size(), 0, mesh.size(), block);
  AddGlobalEntries(mesh, L, facets, 0, mesh.size(), 0, mesh.size(), block);
  return A;
}

double MaxCurrentError(const Mesh& mesh, const Solution& a, const Solution& b) {
  const auto Ia = ElectrodeCurrents(mesh, a, kGamma), Ib = ElectrodeCurrents(mesh, b, kGamma);
  double worst = 0.0;
  for (std::size_t i = 0; i < Ia.size(); ++i)
    worst = std::max(worst, std::abs(Ia[i] - Ib[i]) / std::abs(Ib[i]));
  return worst;
}

TEST(CompressedSystem, ProductAndRightHandSideMatchTheDenseAssembly) {
  for (const bool tank : {true, false}) {
    const Mesh mesh = Scene(tank, 1.0);
    const SolveOptions options;
    Eigen::VectorXd b;
    const Eigen::MatrixXd A = DenseMatrix(mesh, options, b);
    CompressOptions c;
    c.hmatrix.tolerance = 1e-8;
    const CompressedSystem system(mesh, options, c);
    ASSERT_EQ(system.layout().size, A.rows());
    std::mt19937 rng(11);
    std::normal_distribution<double> g;
    Eigen::VectorXd x(A.rows()), y;
    for (int i = 0; i < x.size(); ++i) x(i) = g(rng);
    system.Apply(x, y);
    const double err = (y - A * x).norm() / (A * x).norm();
    const double rhs_err = (system.rhs() - b).norm() / b.norm();
    const CompressedStats st = system.Stats();
    std::printf("%s: %d triangles, product error %.2e, rhs error %.2e, %.1f of %.1f MB\n",
                tank ? "tank" : "unbounded", mesh.size(), err, rhs_err, st.bytes / 1e6,
                2.0 * st.dense_bytes / 1e6);
    EXPECT_LT(err, 1e-8);
    EXPECT_LT(rhs_err, 1e-8);
    if (tank) {
      EXPECT_LT(st.bytes, 2 * st.dense_bytes * 7 / 10);  // of the two dense layers
    }
  }
}

// The currents to 1e-6 of the dense solve at the default tolerance, and further from it at 100
// times the tolerance (on the robot, Bem3dModel.StepAndCompressedMatchDenseInTheTank, 100 times
// misses 1e-6).
TEST(SolveCompressed3, CurrentsMatchTheDenseSolve) {
  const Mesh mesh = Scene(true, 0.8);
  const Solution dense = SolveDense(mesh);
  CompressedStats st;
  const Solution fast = SolveCompressed(mesh, {}, {}, &st);
  const double err = MaxCurrentError(mesh, fast, dense);
  std::printf("%d triangles: current error %.2e, %d iterations, residual %.1e, ranks <= %d\n",
              mesh.size(), err, st.iterations, st.residual, st.max_rank);
  EXPECT_LT(err, 1e-6);
  EXPECT_TRUE(st.converged);
  EXPECT_LT(st.iterations, 60);
  EXPECT_NEAR(fast.floating_potential[1], dense.floating_potential[1],
              1e-5 * std::abs(dense.floating_potential[1]));
  CompressOptions loose;
  loose.hmatrix.tolerance = 100 * CompressOptions{}.hmatrix.tolerance;
  const double loose_err = MaxCurrentError(mesh, SolveCompressed(mesh, {}, loose), dense);
  std::printf("tolerance x100: current error %.2e\n", loose_err);
  EXPECT_GT(loose_err, 10 * err);
}

TEST(SolveCompressed3, UnboundedWaterAndAGaugedTank) {
  // Unbounded: both conditions at infinity.
  for (const Infinity inf : {Infinity::kZeroCurrent, Infinity::kGrounded}) {
    const Mesh mesh = Scene(false, 1.0);
    SolveOptions o;
    o.infinity = inf;
    const double err = MaxCurrentError(mesh, SolveCompressed(mesh, o), SolveDense(mesh, o));
    EXPECT_LT(err, 1e-6) << static_cast<int>(inf);
  }
  // A closed tank of insulating walls with a flux through two patches of the floor and no
  // Dirichlet data: the gauge row.
  Mesh mesh;
  BoxSurface box;
  box.lo = Vec3(-0.2, -0.15, 0.0);
  box.hi = Vec3(0.2, 0.15, 0.15);
  box.element_m = 0.02;
  AddBox(mesh, box);
  for (int m = 0; m < mesh.size(); ++m) {
    Triangle& t = mesh.triangles[m];
    const Vec3 c = mesh.FacetOf(m).centroid;
    if (c.z() < 1e-9 && std::abs(c.y()) < 0.05) {
      t.bc = ElementBc{Bc::kNeumann, c.x() > 0.1 ? 1.0 : (c.x() < -0.1 ? -1.0 : 0.0), -1};
    }
  }
  const Solution dense = SolveDense(mesh), fast = SolveCompressed(mesh);
  const double scale = dense.phi.cwiseAbs().maxCoeff();
  EXPECT_GT(scale, 0.0);
  EXPECT_LT((fast.phi - dense.phi).cwiseAbs().maxCoeff(), 1e-6 * scale);
}

TEST(SolveCompressed3, BadOptionsAndAnUnconvergedSolveAreOneClearError) {
  const Mesh mesh = Scene(true, 1.0);
  const auto message = [&](const CompressOptions& c) -> std::string {
    try {
      SolveCompressed(mesh, {}, c);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  CompressOptions c;
  c.hmatrix.tolerance = 0.0;
  EXPECT_NE(message(c).find("tolerance must lie in (0, 1)"), std::string::npos);
  c.hmatrix.tolerance = 1.0;
  EXPECT_NE(message(c).find("tolerance must lie in (0, 1)"), std::string::npos);
  c = {};
  c.precondition_size = 4;
  EXPECT_NE(message(c).find("precondition_size"), std::string::npos);
  c = {};
  c.gmres_max_iterations = 2;
  EXPECT_NE(message(c).find("did not reach"), std::string::npos) << message(c);
}

// The scene of Scene() without its electrodes, and a "robot": the two electrode spheres and an
// insulating sphere between them, moved along x and turned about z by step k.
Mesh StillScene(bool tank, double scale) {
  Mesh all = Scene(tank, scale), scene;
  Mesh only;
  only.vertices = all.vertices;
  for (const Boundary& b : all.boundaries) {
    if (b.kind == BoundaryKind::kMixed && !b.outer) continue;  // the electrodes
    Boundary nb = b;
    nb.first = only.size();
    for (int m = b.first; m < b.first + b.count; ++m) only.triangles.push_back(all.triangles[m]);
    for (int m = nb.first; m < nb.first + nb.count; ++m)
      only.triangles[m].boundary = static_cast<int>(only.boundaries.size());
    only.boundaries.push_back(nb);
  }
  return only;
}

Mesh MovingRobot(int k, double scale) {
  Mesh robot;
  const double a = 0.05 * k, x0 = -0.05 + 0.004 * k;
  const Vec3 c(x0, 0.01 * std::sin(a), 0.1), axis(std::cos(a), std::sin(a), 0.0);
  for (int i = 0; i < 3; ++i) {
    const double r = i == 1 ? 0.012 : 0.01;
    RingSurface s = Sphere(c + (i - 1) * 0.04 * axis, r, static_cast<int>(8 / scale));
    if (i != 1) {
      const double v = i ? 5.0 : -5.0;
      const int id = i / 2;
      s.bc = [v, id](const Vec3&, double) { return ElementBc{Bc::kDirichlet, v, id}; };
    }
    AddRingSurface(robot, s);
  }
  return robot;
}

TEST(CompressedStep, MatchesAFreshDenseSolveAlongASwim) {
  for (const bool tank : {true, false}) {
    CompressedStep step(StillScene(tank, 1.0));
    std::vector<int> iterations;
    double worst = 0.0;
    for (int k = 0; k < 6; ++k) {
      StepStats st;
      const Solution fast = step.Solve(MovingRobot(k, 1.0), &st);
      const Mesh& mesh = step.combined();
      const double err = MaxCurrentError(mesh, fast, SolveDense(mesh));
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-6) << "step " << k << (tank ? " in the tank" : " unbounded");
      EXPECT_FALSE(st.fell_back) << k;
      EXPECT_LT(st.check_residual, 10 * CompressOptions{}.gmres_tolerance) << k;
      iterations.push_back(st.solve.iterations);
      // The first step starts from zero, the others from the last step's unknowns.
      if (k == 0) {
        EXPECT_EQ(st.solve.initial_residual, 1.0);
      } else {
        EXPECT_LT(st.solve.initial_residual, 0.1) << k;
      }
      std::printf("step %d: %d iterations from a residual %.1e\n", k, st.solve.iterations,
                  st.solve.initial_residual);
    }
    std::printf("%s: worst current error %.2e\n", tank ? "tank" : "unbounded", worst);
  }
}

// Rigid groups: each sphere of the moving robot moves rigidly (it translates), so its own layers
// are kept after the first step; the three together do not (the line of centres turns while
// each sphere's mesh does not), so a group of all three is found not rigid and remade. Both
// follow the fresh dense solve. The same in unbounded water with no scene at all (the free-space
// table's solves): the groups are kept there too.
TEST(CompressedStep, KeepsTheLayersOfRigidGroupsOnlyWhileTheyMoveRigidly) {
  for (const bool empty : {false, true})
    for (const bool per_sphere : {true, false}) {
      CompressedStep step(empty ? Mesh{} : StillScene(true, 1.0));
      const std::string where = empty ? " in empty water" : " in the tank";
      for (int k = 0; k < 3; ++k) {
        const Mesh robot = MovingRobot(k, 1.0);
        std::vector<int> groups(robot.size());
        for (int m = 0; m < robot.size(); ++m)
          groups[m] = per_sphere ? robot.triangles[m].boundary : 0;
        StepStats st;
        const Solution fast = step.Solve(robot, groups, &st);
        EXPECT_EQ(st.kept_groups, k == 0 || !per_sphere ? 0 : 3) << k << " " << per_sphere << where;
        EXPECT_LT(MaxCurrentError(step.combined(), fast, SolveDense(step.combined())), 1e-6)
            << "step " << k << (per_sphere ? ", a group per sphere" : ", one group") << where;
        EXPECT_FALSE(st.fell_back) << k << where;
      }
    }
  CompressedStep step(StillScene(true, 1.0));
  const Mesh robot = MovingRobot(0, 1.0);
  const std::vector<int> short_list(robot.size() - 1, 0);
  EXPECT_THROW(step.Solve(robot, short_list), InputError);
}

TEST(CompressedStep, FallsBackToAFreshSolveWhenItsBudgetIsMissed) {
  CompressedStep step(StillScene(true, 1.0), {}, {}, /*step_iterations=*/1);
  StepStats st;
  const Solution x = step.Solve(MovingRobot(0, 1.0), &st);
  EXPECT_TRUE(st.fell_back);
  EXPECT_LT(MaxCurrentError(step.combined(), x, SolveDense(step.combined())), 1e-6);
  // A robot with a floating body is not a step's robot.
  Mesh robot = MovingRobot(1, 1.0);
  robot.boundaries[1].kind = BoundaryKind::kFloating;
  EXPECT_THROW(step.Solve(robot), InputError);
  EXPECT_THROW(CompressedStep(StillScene(true, 1.0), {}, {}, 0), InputError);
}

}  // namespace
}  // namespace efish::bem3d
