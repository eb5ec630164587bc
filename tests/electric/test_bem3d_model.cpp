// The 3-D electric model: the extruded robot is a closed surface with its electrodes on mesh
// edges, currents come out in amperes and conserve, the step path matches the dense one, and
// what the 3-D model does not hold is refused.
#include "efish/electric/bem3d_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "efish/bem3d/solver.h"
#include "efish/core/error.h"

namespace efish {
namespace {

Meshing3 Coarse() {
  Meshing3 m;
  m.robot_element_m = 0.012;
  m.tank_element_m = 0.25;
  m.tank_focus_element_m = 0.06;
  return m;
}

TEST(RobotMesh3, IsClosedWithFifteenMillimetreElectrodes) {
  const RobotGeometry g;
  for (const auto& q : {std::array<double, 2>{0.0, 0.0}, std::array<double, 2>{0.5, -0.4}}) {
    const bem3d::Mesh mesh = BuildRobotMesh3(g, Pose2{Vec2(0.1, -0.2), 0.3}, q, 0.15, Coarse());
    EXPECT_NO_THROW(bem3d::ValidateMesh(mesh));
    std::array<double, 5> area{};
    for (int t = 0; t < mesh.size(); ++t) {
      const int e = mesh.triangles[t].bc.electrode;
      if (e >= 0) area[e] += mesh.FacetOf(t).area;
      // Electrodes sit within 7.5 mm of the axis height.
      if (e >= 0) {
        for (int v : mesh.triangles[t].v)
          EXPECT_LE(std::abs(mesh.vertices[v].z() - 0.15), 0.0075 + 1e-12);
      }
    }
    for (int e : {0, 2, 3, 4}) EXPECT_NEAR(area[e], 0.015 * 0.015, 1e-9) << "e" << e + 1;
    EXPECT_NEAR(area[1], 0.015 * 0.015, 0.02 * 0.015 * 0.015);  // the nose arc, by chords
  }
}

TEST(Bem3dModel, UnboundedRobotConservesAndHasThePapersSigns) {
  Bem3dModel::Options o;
  o.meshing = Coarse();
  o.method = Bem3dModel::Method::kDense;
  Bem3dModel model(Scene{}, RobotGeometry{}, o);
  const ElectricSolution s = model.Solve(RobotPose{Pose2{}, {0, 0}});
  ASSERT_EQ(s.currents_A.size(), 5u);
  for (int i : {0, 1, 2}) EXPECT_GT(s.currents_A[i], 0.0) << i;  // -5 V measurement electrodes
  for (int i : {3, 4}) EXPECT_LT(s.currents_A[i], 0.0) << i;     // +5 V discharge electrodes
  double sum = 0.0, largest = 0.0;
  for (double I : s.currents_A) {
    sum += I;
    largest = std::max(largest, std::abs(I));
  }
  EXPECT_LT(std::abs(sum), 1e-10 * largest);
  EXPECT_LT(std::abs(s.conservation_residual_A), 1e-10 * largest);
  // Left and right mirror each other (to the caps' triangulation).
  EXPECT_NEAR(s.currents_A[0] / s.currents_A[2], 1.0, 0.02);
  EXPECT_NEAR(s.currents_A[3] / s.currents_A[4], 1.0, 0.02);
}

TEST(Bem3dModel, StepMatchesDenseInTheTank) {
  Scene scene;
  scene.tank = Shape::Rectangle(Vec2::Zero(), Vec2(1.0, 0.6));
  Bem3dModel::Options o;
  o.meshing = Coarse();
  o.depth_m = 0.2;
  o.axis_height_m = 0.08;
  o.method = Bem3dModel::Method::kDense;
  Bem3dModel dense(scene, RobotGeometry{}, o);
  o.method = Bem3dModel::Method::kStep;
  Bem3dModel step(scene, RobotGeometry{}, o);
  for (int k = 0; k < 2; ++k) {
    const RobotPose pose{Pose2{Vec2(0.1 + 0.05 * k, 0.02 * k), 0.2 * k}, {0.2 * k, -0.1}};
    const ElectricSolution a = dense.Solve(pose), b = step.Solve(pose);
    ASSERT_EQ(a.elements, b.elements);
    for (int i = 0; i < 5; ++i)
      EXPECT_NEAR(b.currents_A[i], a.currents_A[i], 1e-10 * std::abs(a.currents_A[i]));
    EXPECT_LT(std::abs(a.conservation_residual_A), 1e-10 * std::abs(a.currents_A[1]));
  }
}

TEST(Bem3dModel, RefusesWhatItDoesNotHold) {
  Scene scene;
  scene.tank = Shape::Rectangle(Vec2::Zero(), Vec2(1.0, 0.6));
  Bem3dModel::Options o;
  o.meshing = Coarse();
  o.depth_m = 0.05;  // shallower than the body
  EXPECT_THROW(Bem3dModel(scene, RobotGeometry{}, o), InputError);
  o.depth_m = 0.3;
  scene.objects.push_back({"A", Shape::Circle(Vec2(0.2, 0.1), 0.05)});
  EXPECT_THROW(Bem3dModel(scene, RobotGeometry{}, o), InputError);
  scene.objects.clear();
  scene.tank = Shape::Rectangle(Vec2::Zero(), Vec2(1.0, 0.6), 0.3);  // not axis-aligned
  EXPECT_THROW(Bem3dModel(scene, RobotGeometry{}, o), InputError);
  scene.tank = Shape::Rectangle(Vec2::Zero(), Vec2(1.0, 0.6));
  Bem3dModel model(scene, RobotGeometry{}, o);
  EXPECT_THROW(model.Check(RobotPose{Pose2{Vec2(0.52, 0.0), 0.0}, {0, 0}}),
               InputError);  // nose out
  EXPECT_THROW(model.Check(RobotPose{Pose2{Vec2(0.0, 0.29), 0.0}, {0, 0}}), InputError);  // side
  EXPECT_NO_THROW(model.Check(RobotPose{Pose2{Vec2(0.2, 0.0), 0.0}, {0, 0}}));
}

}  // namespace
}  // namespace efish
