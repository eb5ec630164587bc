#include "efish/electric/meshing.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "efish/bem/solver.h"
#include "efish/bem/step_solver.h"
#include "efish/core/error.h"
#include "efish/scenario/mapping.h"

namespace efish {
namespace {

scenario::Scenario Default() {
  return scenario::ParseScenario(
      "schema_version: 1\nobjects: [{name: A, center_m: [0.1, -0.12], radius_m: 0.05}]\n",
      "t.yaml");
}

electric::ElectricMeshing DefaultMeshing() {
  return {0.01, 0.004};
}

TEST(RobotOutline, StaysASimpleContourOverTheJointRange) {
  model::RobotGeometry g;
  g.Validate();
  for (double q1 = -90; q1 <= 90; q1 += 7.5) {
    for (double q2 = -90; q2 <= 90; q2 += 7.5) {
      const Pose2 nose{Vec2(0.1, -0.2), 0.7};
      const TaggedPolygon p = model::RobotOutline(g, nose, {DegToRad(q1), DegToRad(q2)});
      EXPECT_FALSE(FindSelfIntersection(p.vertices).has_value()) << q1 << " " << q2;
      EXPECT_GT(SignedArea(p.vertices), 0.0);
      const bem::Mesh m =
          electric::BuildRobotMesh(g, nose, {DegToRad(q1), DegToRad(q2)}, DefaultMeshing());
      EXPECT_NO_THROW(bem::ValidateMesh(m)) << q1 << " " << q2;
    }
  }
}

TEST(RobotOutline, ElectrodesHaveTheirSizeAndPlace) {
  model::RobotGeometry g;
  const TaggedPolygon p = model::RobotOutline(g, Pose2{}, {0.0, 0.0});
  double length[6] = {0, 0, 0, 0, 0, 0};
  Vec2 centre[6];
  for (auto& c : centre) c.setZero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double l = (p.End(i) - p.Start(i)).norm();
    length[p.tags[i]] += l;
    centre[p.tags[i]] += l * 0.5 * (p.Start(i) + p.End(i));
  }
  for (int e = 1; e <= 5; ++e) {
    centre[e] /= length[e];
    EXPECT_NEAR(length[e], 0.015, e == 2 ? 1e-4 : 1e-12) << "e" << e;  // e2: chords of the arc
  }
  EXPECT_NEAR(centre[1].x(), -0.065, 1e-12);  // left side of the head
  EXPECT_NEAR(centre[1].y(), 0.020, 1e-12);
  EXPECT_NEAR(centre[3].y(), -0.020, 1e-12);  // right side
  EXPECT_NEAR(centre[2].y(), 0.0, 1e-12);     // nose
  EXPECT_NEAR(centre[4].x(), -0.350, 1e-12);  // fin, 40 mm before the tail tip
  EXPECT_NEAR(centre[4].y(), 0.002, 1e-12);
  EXPECT_NEAR(centre[5].y(), -0.002, 1e-12);
  // The outline encloses the body: 40 mm modules to the fin, then the 4 mm fin (the nose arc's
  // chords lose ~ pi r^2 (pi/n)^2 / 12 of its half disc: fine chords here).
  g.arc_segment_m = 0.0005;
  const TaggedPolygon fine = model::RobotOutline(g, Pose2{}, {0.0, 0.0});
  const double area = 0.04 * (0.310 - 0.020) + 0.5 * kPi * 0.02 * 0.02 + 0.004 * 0.080;
  EXPECT_NEAR(SignedArea(fine.vertices), area, 1e-7);
}

// A coarser skin (electric.robot_skin_element_size_m) coarsens only the skin between the graded
// zones: the electrodes and the elements within the graded zones at their edges are those of
// the uniform mesh, element for element, and the skin between them is cut at the coarser size.
TEST(RobotMesh, ACoarserSkinKeepsTheElectrodesAndTheGradedZones) {
  model::RobotGeometry g;
  const Pose2 nose{Vec2(0.1, -0.2), 0.7};
  const std::array<double, 2> q = {DegToRad(20.0), DegToRad(-15.0)};
  const electric::ElectricMeshing uniform = DefaultMeshing();
  electric::ElectricMeshing coarse = uniform;
  coarse.robot_skin_element_m = 0.008;
  const bem::Mesh a = electric::BuildRobotMesh(g, nose, q, uniform),
                  b = electric::BuildRobotMesh(g, nose, q, coarse);
  EXPECT_NO_THROW(bem::ValidateMesh(b));
  // The electrodes' edges; the graded zones reach 3 x 4 mm from them.
  std::vector<Vec2> edges;
  for (int i = 0; i < a.size(); ++i) {
    const bem::Element &e = a.elements[i], &next = a.elements[(i + 1) % a.size()];
    if (e.bc.electrode != next.bc.electrode) edges.push_back(e.b);
  }
  ASSERT_EQ(edges.size(), 10u);
  auto fine_part = [&](const bem::Mesh& m) {  // the electrodes and the elements at their edges
    std::vector<std::pair<Vec2, Vec2>> out;
    for (const bem::Element& e : m.elements) {
      double d = 1.0;
      for (const Vec2& p : edges) d = std::min({d, (e.a - p).norm(), (e.b - p).norm()});
      if (e.bc.type == bem::Bc::kDirichlet || d < 0.0119) out.emplace_back(e.a, e.b);
    }
    return out;
  };
  const auto fa = fine_part(a), fb = fine_part(b);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t i = 0; i < fa.size(); ++i) {
    EXPECT_EQ((fa[i].first - fb[i].first).norm(), 0.0) << i;
    EXPECT_EQ((fa[i].second - fb[i].second).norm(), 0.0) << i;
  }
  double longest = 0.0, total_a = 0.0, total_b = 0.0;
  for (const bem::Element& e : a.elements) total_a += e.Length();
  for (const bem::Element& e : b.elements) {
    longest = std::max(longest, e.Length());
    total_b += e.Length();
  }
  EXPECT_NEAR(total_b, total_a, 1e-12);  // the same outline
  EXPECT_LE(longest, 0.008 + 1e-12);
  EXPECT_GT(longest, 0.006);             // the skin is coarser...
  EXPECT_LT(b.size(), 0.85 * a.size());  // ...with fewer elements
  EXPECT_EQ(b.ElectrodeCount(), a.ElectrodeCount());
  coarse.robot_skin_element_m = uniform.robot_element_m;  // the same size: the same mesh
  const bem::Mesh c = electric::BuildRobotMesh(g, nose, q, coarse);
  ASSERT_EQ(c.size(), a.size());
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_EQ(c.elements[i].a, a.elements[i].a);
    EXPECT_EQ(c.elements[i].b, a.elements[i].b);
  }
}

double Largest(const std::vector<double>& I) {
  double m = 0.0;
  for (double x : I) m = std::max(m, std::abs(x));
  return m;
}

TEST(ElectricScene, SymmetricRobotHasEqualSideCurrents) {
  scenario::Scenario s = Default();
  s.objects.clear();
  const bem::Mesh scene = electric::BuildSceneMesh(scenario::SceneOf(s), DefaultMeshing());
  const bem::Mesh robot = electric::BuildRobotMesh(
      model::RobotGeometry{}, Pose2{Vec2(0.2, 0.0), 0.0}, {0, 0}, DefaultMeshing());
  bem::Mesh all = scene;
  bem::Append(all, robot);
  const auto I = bem::ElectrodeCurrents(all, bem::SolveDense(all), 0.04, 0.0165);
  EXPECT_NEAR(I[0] / I[2], 1.0, 1e-9);
  EXPECT_NEAR(I[3] / I[4], 1.0, 1e-9);
  EXPECT_GT(I[0], 0.0);  // into the -5 V head electrodes
  EXPECT_LT(I[3], 0.0);  // out of the +5 V fin electrodes
}

TEST(ElectricScene, ObjectOnTheRightLowersTheRightCurrent) {
  scenario::Scenario s = Default();
  const bem::Mesh scene = electric::BuildSceneMesh(scenario::SceneOf(s), DefaultMeshing());
  // Object A at (0.1, -0.12); the robot passes above it, so A is on its right.
  const bem::Mesh robot = electric::BuildRobotMesh(
      model::RobotGeometry{}, Pose2{Vec2(0.17, -0.05), 0.0}, {0, 0}, DefaultMeshing());
  bem::Mesh all = scene;
  bem::Append(all, robot);
  const auto I = bem::ElectrodeCurrents(all, bem::SolveDense(all), 0.04, 0.0165);
  EXPECT_LT(I[2], I[0]);  // e3 (right) below e1 (left): an insulator lowers the current
}

TEST(ElectricScene, CurrentsIndependentOfTheLengthUnit) {
  const scenario::Scenario s = Default();
  const bem::Mesh scene = electric::BuildSceneMesh(scenario::SceneOf(s), DefaultMeshing());
  const bem::Mesh robot = electric::BuildRobotMesh(
      model::RobotGeometry{}, Pose2{Vec2(-0.3, 0.1), 0.4}, {0.3, -0.2}, DefaultMeshing());
  bem::Mesh m = scene;
  bem::Append(m, robot);
  bem::Mesh mm = m;
  for (auto& e : mm.elements) {
    e.a *= 1000.0;
    e.b *= 1000.0;
  }
  const auto I = bem::ElectrodeCurrents(m, bem::SolveDense(m), 0.04, 0.0165);
  const auto Imm = bem::ElectrodeCurrents(mm, bem::SolveDense(mm), 0.04, 0.0165);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(Imm[i] / I[i], 1.0, 1e-9) << i;
}

TEST(ElectricScene, ConservationResidualAtTheDefaultMesh) {
  const scenario::Scenario s = Default();
  const bem::Mesh scene = electric::BuildSceneMesh(scenario::SceneOf(s), DefaultMeshing());
  bem::StepSolver solver(scene);
  for (int k = 0; k < 6; ++k) {
    const Pose2 nose{Vec2(-0.6 + 0.12 * k, 0.03 * k), 0.1 * k};
    const bem::Mesh robot = electric::BuildRobotMesh(
        model::RobotGeometry{}, nose, {0.4 * std::sin(k), 0.4 * std::cos(k)}, DefaultMeshing());
    electric::ValidateElectricScene(scene, robot);
    const bem::Solution sol = solver.Solve(robot);
    const auto I = bem::ElectrodeCurrents(solver.combined(), sol, 0.04, 0.0165);
    const double residual = bem::ConservationResidual(solver.combined(), sol, 0.04, 0.0165);
    EXPECT_LT(std::abs(residual), 1e-6 * Largest(I)) << "pose " << k;
    // The step path against the dense reference on the real robot geometry.
    bem::SolveOptions opt;
    opt.log_scale = solver.log_scale();
    const auto Iref = bem::ElectrodeCurrents(solver.combined(),
                                             bem::SolveDense(solver.combined(), opt), 0.04, 0.0165);
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(I[i] / Iref[i], 1.0, 1e-10);
  }
}

TEST(ElectricScene, BadGeometryIsAnInputError) {
  scenario::Scenario s = Default();
  const bem::Mesh scene = electric::BuildSceneMesh(scenario::SceneOf(s), DefaultMeshing());
  const bem::Mesh on_object = electric::BuildRobotMesh(
      model::RobotGeometry{}, Pose2{Vec2(0.15, -0.1), 0}, {0, 0}, DefaultMeshing());
  EXPECT_THROW(electric::ValidateElectricScene(scene, on_object), InputError);
  const bem::Mesh outside = electric::BuildRobotMesh(
      model::RobotGeometry{}, Pose2{Vec2(3.0, 0.0), 0}, {0, 0}, DefaultMeshing());
  EXPECT_THROW(electric::ValidateElectricScene(scene, outside), InputError);
  s.objects.push_back(s.objects[0]);  // two identical objects overlap
  EXPECT_THROW(electric::ValidateElectricScene(
                   electric::BuildSceneMesh(scenario::SceneOf(s), DefaultMeshing()), bem::Mesh{}),
               InputError);
}

}  // namespace
}  // namespace efish
