// The 2-D electric model behind the ElectricModel interface: the step path against the dense
// reference, the field against the currents' own solve, and the checks.
#include "efish/electric/bem2d_model.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <set>

#include <cmath>

#include "efish/core/convergence.h"
#include "efish/core/error.h"

namespace efish {
namespace {

model::Scene TankWithCylinder() {
  model::Scene s;
  s.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(1.0, 0.8));
  s.objects.push_back({"A",
                       model::Shape::Circle(Vec2(0.0, -0.12), 0.04),
                       model::Material::kInsulating,
                       0.0,
                       {},
                       {}});
  return s;
}

electric::Bem2dModel::Options Coarse(electric::Bem2dModel::Method method) {
  electric::Bem2dModel::Options o;
  o.meshing = {0.02, 0.008};
  o.method = method;
  return o;
}

TEST(Bem2dModel, StepSolverMatchesTheDenseSolveAlongAPath) {
  electric::Bem2dModel dense(TankWithCylinder(), model::RobotGeometry{},
                             Coarse(electric::Bem2dModel::Method::kDense));
  electric::Bem2dModel step(TankWithCylinder(), model::RobotGeometry{},
                            Coarse(electric::Bem2dModel::Method::kStep));
  for (int k = 0; k < 4; ++k) {
    const electric::RobotPose pose{Pose2{Vec2(-0.1 + 0.05 * k, 0.02 * k), 0.1 * k},
                                   {0.3, -0.2 * k}};
    const electric::ElectricSolution a = dense.Solve(pose), b = step.Solve(pose);
    ASSERT_EQ(a.elements, b.elements);
    ASSERT_EQ(a.currents_A.size(), 5u);
    for (int i = 0; i < 5; ++i)
      EXPECT_NEAR(b.currents_A[i], a.currents_A[i], 1e-9 * std::abs(a.currents_A[i])) << k;
    // A closed insulating tank conserves current.
    double largest = 0.0;
    for (double I : a.currents_A) largest = std::max(largest, std::abs(I));
    EXPECT_LT(std::abs(a.conservation_residual_A), 1e-3 * largest);
  }
}

// What the model draws for scene.json: the scene's outlines before a solve; after one, the robot
// too, as the solve meshed it (its boundary's nodes at the pose).
TEST(Bem2dModel, LastOutlinesAddTheRobotAsTheSolveMeshedIt) {
  electric::Bem2dModel model(TankWithCylinder(), model::RobotGeometry{},
                             Coarse(electric::Bem2dModel::Method::kDense));
  const auto names = [](const std::vector<electric::SceneOutline>& outlines) {
    std::vector<std::string> out;
    for (const electric::SceneOutline& o : outlines) out.push_back(o.name);
    return out;
  };
  const std::vector<std::string> scene = {"tank", "object 'A'"};
  EXPECT_EQ(names(model.Outlines()), scene);
  EXPECT_EQ(names(model.LastOutlines()), scene);
  const electric::RobotPose pose{Pose2{Vec2(0.1, 0.05), 0.3}, {0.2, -0.1}};
  model.Solve(pose);
  const std::vector<electric::SceneOutline> last = model.LastOutlines();
  ASSERT_EQ(names(last), (std::vector<std::string>{"tank", "object 'A'", "robot"}));
  EXPECT_EQ(names(model.Outlines()), scene);
  // The robot's outline lies around its nose: every node within a body length of it.
  for (const Vec2& p : last[2].vertices_m) EXPECT_LT((p - pose.nose.position).norm(), 0.4);
  EXPECT_GT(last[2].vertices_m.size(), 20u);
}

// The default scenario's scene: the 2 m x 1.5 m tank and the cylinder of radius 5 cm.
model::Scene DefaultScene() {
  model::Scene scene;
  scene.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(2.0, 1.5));
  scene.objects.push_back({"A",
                           model::Shape::Circle(Vec2(0.1, -0.12), 0.05),
                           model::Material::kInsulating,
                           0.0,
                           {},
                           {}});
  return scene;
}
// The default element sizes, solved by `method`.
electric::Bem2dModel::Options Defaults(electric::Bem2dModel::Method method) {
  electric::Bem2dModel::Options o;
  o.method = method;
  return o;
}

// The fast step (bem::FastStepSolver) against the dense reference in the default scene (the
// 2 m x 1.5 m tank, the cylinder of radius 5 cm, the default element sizes: M ~ 1000), along a
// swim that passes the cylinder 2 cm off, noses up to the right wall (2 cm) and runs along the
// top wall (1.5-5 cm, as the tail swings), the joints swinging as in the gait.
TEST(Bem2dModel, FastStepMatchesTheDenseSolveAlongASwimPastAnObjectAndWalls) {
  const model::Scene scene = DefaultScene();
  electric::Bem2dModel dense(scene, model::RobotGeometry{},
                             Defaults(electric::Bem2dModel::Method::kDense));
  electric::Bem2dModel fast(scene, model::RobotGeometry{},
                            Defaults(electric::Bem2dModel::Method::kFast));
  std::vector<Pose2> noses;
  for (int k = 0; k < 6; ++k) noses.push_back({Vec2(-0.2 + 0.1 * k, -0.03), 0.0});  // the object
  for (double x : {0.6, 0.8, 0.95, 0.98}) noses.push_back({Vec2(x, 0.35), 0.0});    // the wall
  for (double x : {0.6, 0.3, 0.0}) noses.push_back({Vec2(x, 0.68), kPi});  // along the top wall
  int near = 0;
  for (std::size_t k = 0; k < noses.size(); ++k) {
    const double phase = 1.3 * static_cast<double>(k);
    const electric::RobotPose pose{noses[k],
                                   {0.15 * std::sin(phase), 0.15 * std::sin(phase - 1.5)}};
    dense.Check(pose);  // a real pose: in the water, clear of the cylinder
    const electric::ElectricSolution a = dense.Solve(pose), b = fast.Solve(pose);
    ASSERT_EQ(a.elements, b.elements);
    for (int i = 0; i < 5; ++i)
      EXPECT_NEAR(b.currents_A[i], a.currents_A[i], 1e-8 * std::abs(a.currents_A[i]))
          << "pose " << k << " electrode " << i;
    near = std::max(near, fast.fast_stats()->near_elements);
  }
  EXPECT_GT(fast.last_mesh().size(), 900);     // M ~ 1000
  EXPECT_EQ(fast.fast_stats()->fallbacks, 0);  // every step through the expansions
  EXPECT_EQ(fast.fast_stats()->steps, static_cast<long>(noses.size()));
  EXPECT_GT(near, 20);  // and the walls and the cylinder within the exact near field
}

// The AmphiBot swimming at the electric rate (20 Hz) with the default gait, past the cylinder
// (2 cm from it) and then up to the right wall (nose 2 cm from it): after the first step the
// fast step reuses earlier factors (its mesh changes near the joints from step to step), and
// every step's currents stay within 1e-8 of the dense solve.
TEST(Bem2dModel, FastStepsOnEarlierFactorsMatchTheDenseSolveAlongASwim) {
  const model::Scene scene = DefaultScene();
  electric::Bem2dModel dense(scene, model::RobotGeometry{},
                             Defaults(electric::Bem2dModel::Method::kDense));
  electric::Bem2dModel fast(scene, model::RobotGeometry{},
                            Defaults(electric::Bem2dModel::Method::kFast));
  const double a = 25.0 * kPi / 180, w = 2 * kPi * 0.8;
  std::vector<electric::RobotPose> poses;
  for (int k = 0; k < 12; ++k) {  // past the cylinder
    const double t = 0.05 * k;
    poses.push_back({Pose2{Vec2(0.05 + 0.0065 * k, -0.03), 0.0},
                     {a * std::sin(w * t), a * std::sin(w * t - 1.0)}});
  }
  for (int k = 0; k < 12; ++k) {  // up to the right wall
    const double t = 0.05 * k;
    poses.push_back({Pose2{Vec2(0.908 + 0.0065 * k, 0.3), 0.0},
                     {a * std::sin(w * t + 2.0), a * std::sin(w * t + 1.0)}});
  }
  std::set<int> sizes;
  double worst = 0.0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    dense.Check(poses[k]);  // a real pose: in the water, clear of the cylinder and the wall
    const electric::ElectricSolution ref = dense.Solve(poses[k]), got = fast.Solve(poses[k]);
    ASSERT_EQ(ref.elements, got.elements);
    sizes.insert(got.elements);
    for (int i = 0; i < 5; ++i) {
      EXPECT_NEAR(got.currents_A[i], ref.currents_A[i], 1e-8 * std::abs(ref.currents_A[i]))
          << "step " << k << " electrode " << i;
      worst = std::max(worst, std::abs(got.currents_A[i] / ref.currents_A[i] - 1.0));
    }
  }
  const bem::FastStepStats& st = *fast.fast_stats();
  std::printf(
      "worst relative difference from dense: %.2e; self-block pairs kept %.1f %%; %.2f GMRES "
      "iterations a step\n",
      worst, 100.0 * st.kept_pairs / st.self_pairs,
      static_cast<double>(st.iterations) / static_cast<double>(st.iterated));
  EXPECT_EQ(st.fallbacks, 0);
  // The pairs of elements that moved rigidly with one module keep their kernel values.
  EXPECT_GT(st.kept_pairs, st.self_pairs / 10);
  EXPECT_GT(sizes.size(), 2u);  // the robot's mesh changed size along the way
  EXPECT_GE(st.iterated, 18);   // most steps on earlier factors, the jump to the wall included
  EXPECT_EQ(st.iterated + st.factored, static_cast<long>(poses.size()));
  // The preconditioner's block for the elements new near the joints (fast_step.h): 7.5
  // iterations a step; with the diagonal of D there instead 10.1, with its coupling to the
  // shared unknowns taken with the wrong sign 10.8.
  EXPECT_LT(static_cast<double>(st.iterations) / static_cast<double>(st.iterated), 8.5);
}

// The fast step's numbers do not depend on the thread count (core/threads.h): the same swim on
// one and on two OpenMP threads gives the same currents to the last bit, so a closed-loop run,
// which carries every bit along, is the same run on any machine's number of cores.
TEST(Bem2dModel, FastStepGivesTheSameBitsOnOneAndTwoThreads) {
  const model::Scene scene = DefaultScene();
  const double a = 25.0 * kPi / 180, w = 2 * kPi * 0.8;
  std::vector<electric::RobotPose> poses;
  for (int k = 0; k < 6; ++k) {  // past the cylinder, then by the right wall
    const double t = 0.05 * k;
    const Vec2 nose = k < 3 ? Vec2(0.05 + 0.0065 * k, -0.03) : Vec2(0.908 + 0.0065 * k, 0.3);
    poses.push_back({Pose2{nose, 0.0}, {a * std::sin(w * t), a * std::sin(w * t - 1.0)}});
  }
  const int team = omp_get_max_threads();
  std::vector<std::vector<electric::ElectricSolution>> runs;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    electric::Bem2dModel fast(scene, model::RobotGeometry{},
                              Defaults(electric::Bem2dModel::Method::kFast));
    std::vector<electric::ElectricSolution> run;
    for (const electric::RobotPose& pose : poses) run.push_back(fast.Solve(pose));
    EXPECT_GE(fast.fast_stats()->iterated, 3);  // GMRES steps as well as factored ones
    runs.push_back(std::move(run));
  }
  omp_set_num_threads(team);
  for (std::size_t k = 0; k < poses.size(); ++k) {
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(runs[1][k].currents_A[i], runs[0][k].currents_A[i])
          << "step " << k << " electrode " << i << ": relative difference "
          << runs[1][k].currents_A[i] / runs[0][k].currents_A[i] - 1.0;
    }
  }
}

// Prepare factors the scene before the first solve (the coupled loop's first tick then costs
// what the others do) and changes no number: the same currents, bit for bit, as a model that
// factors at its first solve.
TEST(Bem2dModel, PrepareFactorsTheSceneBeforeTheFirstSolveAndChangesNoNumber) {
  const model::Scene scene = DefaultScene();
  electric::Bem2dModel prepared(scene, model::RobotGeometry{},
                                Defaults(electric::Bem2dModel::Method::kFast));
  electric::Bem2dModel lazy(scene, model::RobotGeometry{},
                            Defaults(electric::Bem2dModel::Method::kFast));
  prepared.Prepare();
  ASSERT_NE(prepared.fast_stats(), nullptr);  // the fast step's solver, its scene factored
  EXPECT_EQ(prepared.fast_stats()->steps, 0);
  EXPECT_EQ(lazy.fast_stats(), nullptr);
  const electric::RobotPose pose{Pose2{Vec2(0.05, -0.03), 0.0}, {0.2, -0.1}};
  const electric::ElectricSolution a = prepared.Solve(pose), b = lazy.Solve(pose);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.currents_A[i], b.currents_A[i]) << i;
  prepared.Prepare();  // again: keeps what it made
  EXPECT_EQ(prepared.fast_stats()->steps, 1);
}

TEST(Bem2dModel, CurrentsScaleWithEtaAndTheFieldIsFiniteInTheWater) {
  electric::Bem2dModel::Options o = Coarse(electric::Bem2dModel::Method::kDense);
  electric::Bem2dModel a(TankWithCylinder(), model::RobotGeometry{}, o);
  o.eta_m *= 2;
  electric::Bem2dModel b(TankWithCylinder(), model::RobotGeometry{}, o);
  const electric::RobotPose pose{Pose2{Vec2(0.1, 0.05), 0.0}, {0.0, 0.0}};
  const electric::ElectricSolution sa = a.Solve(pose), sb = b.Solve(pose);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(sb.currents_A[i], 2 * sa.currents_A[i], 1e-12);
  EXPECT_GT(sa.currents_A[1], 0.0);  // into the -5 V nose electrode
  EXPECT_LT(sa.currents_A[3], 0.0);  // out of the +5 V fin electrode
  // In the water the field is finite; inside the insulating cylinder it is not defined.
  const auto f = a.Field({Vec3(0.3, 0.3, 0.0), Vec3(0.0, -0.12, 0.0)});
  EXPECT_TRUE(std::isfinite(f[0].phi_V) && f[0].e_V_m.allFinite());
  EXPECT_TRUE(std::isnan(f[1].phi_V));
  EXPECT_EQ(f[0].e_V_m.z(), 0.0);
}

TEST(Bem2dModel, CheckRefusesARobotAcrossTheScene) {
  electric::Bem2dModel m(TankWithCylinder(), model::RobotGeometry{},
                         Coarse(electric::Bem2dModel::Method::kStep));
  EXPECT_NO_THROW(m.Check(electric::RobotPose{Pose2{Vec2(0.2, 0.1), 0.0}, {0, 0}}));
  EXPECT_THROW(m.Check(electric::RobotPose{Pose2{Vec2(0.1, -0.12), 0.0}, {0, 0}}), InputError);
  EXPECT_THROW(m.Check(electric::RobotPose{Pose2{Vec2(0.6, 0.0), 0.0}, {0, 0}}), InputError);
}

TEST(Bem2dModel, FreeStandingElectrodesWithoutTheRobot) {
  model::Scene s;  // unbounded water, two electrodes
  s.electrodes.push_back({"a", Vec2(-0.1, 0.0), 0.01, 1.0, {}});
  s.electrodes.push_back({"b", Vec2(0.1, 0.0), 0.01, -1.0, {}});
  electric::Bem2dModel::Options o = Coarse(electric::Bem2dModel::Method::kDense);
  o.meshing.scene_element_m = 0.001;
  o.eta_m = 1.0;  // per metre of depth
  electric::Bem2dModel m(s, std::nullopt, o);
  const electric::ElectricSolution sol = m.Solve(std::nullopt);
  ASSERT_EQ(sol.currents_A.size(), 7u);  // ids 0-4 are the robot's (absent), 5 and 6 these
  // Two cylinders at +-1 V: conductance per metre pi gamma / arccosh(d / 2a) (docs/physics.md 2).
  const double expected = 2.0 * kPi * s.conductivity_S_m / std::acosh(0.2 / 0.02);
  EXPECT_NEAR(-sol.currents_A[5], expected, 5e-3 * expected);
  EXPECT_NEAR(sol.currents_A[6], expected, 5e-3 * expected);
}

// Two free-standing electrodes of radius 5 mm, 0.3 m apart, at +-1 V (docs/bem.md, "Element
// sizes"), in unbounded water or a 2 m x 1.5 m insulating tank. Returns the current into the +1 V
// one per metre of depth (eta = 1) with walls of `wall` m and electrode chords of `electrode` m.
double PairCurrent(bool tank, double wall, double electrode, int* elements = nullptr) {
  model::Scene s;
  if (tank) s.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(2.0, 1.5));
  s.electrodes.push_back({"a", Vec2(-0.15, 0.0), 0.005, 1.0, {}});
  s.electrodes.push_back({"b", Vec2(0.15, 0.0), 0.005, -1.0, {}});
  electric::Bem2dModel::Options o;
  o.meshing.scene_element_m = wall;
  o.meshing.electrode_element_m = electrode;
  o.method = electric::Bem2dModel::Method::kDense;
  o.eta_m = 1.0;
  electric::Bem2dModel m(s, std::nullopt, o);
  const electric::ElectricSolution sol = m.Solve(std::nullopt);
  if (elements) *elements = sol.elements;
  return sol.currents_A[5];
}

// The electrodes' own element size sets their accuracy: second order against the exact
// conductance of two cylinders, with the walls' size irrelevant.
TEST(Bem2dModel, SmallElectrodesConvergeAtSecondOrderInTheirOwnElementSize) {
  const double gamma = model::Scene{}.conductivity_S_m;
  const double exact = -2.0 * kPi * gamma / std::acosh(0.3 / 0.01);  // into the +1 V electrode
  ConvergenceStudy study;
  for (int n : {16, 32, 64, 128}) {
    const double h = 2 * kPi * 0.005 / n;
    const double I = PairCurrent(false, 0.1, h);
    study.Add(h, std::abs(I / exact - 1.0));
  }
  EXPECT_GT(study.FittedOrder(), 2.0 - 0.1);
  EXPECT_LT(study.errors().back(), 1e-4);
}

// The target of the element-size study: the pair in the insulating tank within 1e-4 of its
// converged current with coarse walls (5 cm) and 128 chords per electrode, the converged value
// Richardson-extrapolated from 256 and 512 chords with 2.5 cm walls.
TEST(Bem2dModel, PerKindElementSizesResolveSmallElectrodesInATank) {
  const double h256 = 2 * kPi * 0.005 / 256;
  const double fine = PairCurrent(true, 0.025, h256 / 2), mid = PairCurrent(true, 0.025, h256);
  const double converged = fine + (fine - mid) / 3.0;  // second order in the chord length
  int elements = 0;
  const double target = PairCurrent(true, 0.05, 2 * h256, &elements);
  EXPECT_LT(std::abs(target / converged - 1.0), 1e-4) << target << " vs " << converged;
  EXPECT_LT(elements, 400);
  // The same electrodes at the walls' size (12 chords each) are far off: the key matters.
  EXPECT_GT(std::abs(PairCurrent(true, 0.05, 0.05) / converged - 1.0), 1e-3);
}

}  // namespace
}  // namespace efish
