// eta from the 3-D model: the least-squares fit, and MeasureEta on a coarse robot in a tank
// (left and right mirror each other; only bodies with a 2-D counterpart are compared).
#include "efish/studies/eta.h"

#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>

#include "efish/core/error.h"

namespace efish::studies {
namespace {

TEST(FitEta, RecoversAProportionalMapAndMeasuresTheMisfit) {
  const std::vector<double> i2 = {0.09, 0.1, 0.09, -0.14, -0.14};
  std::vector<double> i3;
  for (double x : i2) i3.push_back(0.05 * x);
  const EtaFit exact = FitEta(i2, i3);
  EXPECT_NEAR(exact.eta_m, 0.05, 1e-15);
  EXPECT_NEAR(exact.misfit_relative, 0.0, 1e-14);
  for (double e : exact.per_electrode_m) EXPECT_NEAR(e, 0.05, 1e-15);
  i3[1] *= 1.2;  // the nose electrode draws 20 % more than the map says
  const EtaFit off = FitEta(i2, i3);
  EXPECT_NEAR(off.per_electrode_m[1], 0.06, 1e-15);
  EXPECT_GT(off.eta_m, 0.05);
  EXPECT_LT(off.eta_m, 0.06);
  EXPECT_GT(off.misfit_relative, 0.01);
  EXPECT_THROW(FitEta(i2, {1.0}), InternalError);
}

scenario::Scenario Coarse() {
  scenario::Scenario s = scenario::ParseScenario(
      "schema_version: 1\ntank: {size_m: [1.0, 0.6], depth_m: 0.2}\n"
      "robot: {start: {position_m: [0.2, 0.0]}}\n"
      "electric: {element_size_m: 0.02, robot_element_size_m: 0.008, mesh_3d: "
      "{robot_element_size_m: 0.012, tank_element_size_m: 0.25, tank_focus_element_size_m: "
      "0.06}}\n",
      "coarse.yaml");
  return s;
}

TEST(MeasureEta, GivesOneLengthWithAMirrorSymmetricSpread) {
  const EtaFit f = MeasureEta(Coarse());
  std::printf("eta %.6g m, per electrode %.6g %.6g %.6g %.6g %.6g, misfit %.3g\n", f.eta_m,
              f.per_electrode_m[0], f.per_electrode_m[1], f.per_electrode_m[2],
              f.per_electrode_m[3], f.per_electrode_m[4], f.misfit_relative);
  ASSERT_EQ(f.per_electrode_m.size(), 5u);
  // The meshes' share: the 2-D and 3-D element sizes halved or so move eta by 0.6 % (75.96 ->
  // 75.50 mm); asserted within 2 %.
  scenario::Scenario finer = Coarse();
  finer.electric.meshing.scene_element_m = 0.01;
  finer.electric.meshing.robot_element_m = 0.004;
  finer.electric.mesh_3d.robot_element_size_m = 0.008;
  finer.electric.mesh_3d.tank_element_size_m = 0.15;
  finer.electric.mesh_3d.tank_focus_element_size_m = 0.04;
  const EtaFit g = MeasureEta(finer);
  EXPECT_NEAR(f.eta_m / g.eta_m, 1.0, 0.02) << g.eta_m;
  // The 2-D/3-D ratio of these electrodes (docs/eta.md: 76 mm at the default pose, of the order
  // of the body's height, 57 mm: the 2-D prism is infinitely tall). Within +-13 % of 75 mm: a
  // model whose 2-D or 3-D currents were 15 % off would fail (the bounds were 20 and 80 mm: a
  // factor 2 passed).
  EXPECT_GT(g.eta_m, 0.065);
  EXPECT_LT(g.eta_m, 0.085);
  EXPECT_NEAR(f.per_electrode_m[0] / f.per_electrode_m[2], 1.0, 0.02);
  EXPECT_NEAR(f.per_electrode_m[3] / f.per_electrode_m[4], 1.0, 0.02);
  EXPECT_LT(f.misfit_relative, 0.1);
  EXPECT_GT(f.elements_3d, f.elements_2d);
  // The 3-D mesh's uncertainty (a second mesh at twice the accuracy) against the change the finer
  // meshes make: within a factor 3 either way, the bracket asked of the currents' estimate.
  const double change = std::abs(f.eta_m - g.eta_m);
  std::printf(
      "eta uncertainty %.3g mm (second mesh %d triangles), change on the finer meshes "
      "%.3g mm; neutral pose %.6g mm\n",
      1e3 * f.uncertainty_m, f.uncertainty_elements_3d, 1e3 * change, 1e3 * f.neutral_m);
  EXPECT_LT(f.uncertainty_elements_3d, f.elements_3d);
  EXPECT_GT(f.uncertainty_m, change / 3);
  EXPECT_LT(f.uncertainty_m, 3 * change);
}

// The neutral pose is the robot's middle at the tank's centre whatever the scenario's start; the
// start pose's eta is not.
TEST(MeasureEta, TheNeutralPoseDoesNotDependOnTheStart) {
  const EtaFit f = MeasureEta(Coarse());
  scenario::Scenario moved = Coarse();
  moved.robot.start.position_m = Vec2(-0.15, 0.1);
  moved.robot.start.heading_deg = 40.0;
  const EtaFit g = MeasureEta(moved);
  EXPECT_EQ(f.neutral_m, g.neutral_m);
  EXPECT_NE(f.eta_m, g.eta_m);
  EXPECT_GT(f.neutral_m, 0.065);
  EXPECT_LT(f.neutral_m, 0.085);
}

TEST(MeasureEta, ComparesLikeForLikeOnly) {
  scenario::Scenario s = Coarse();
  scenario::ObjectOptions sphere;
  sphere.shape = scenario::ObjectShape::kSphere;
  sphere.center_m.xy = Vec2(-0.3, 0.2);
  sphere.center_m.z = 0.1;
  s.objects.push_back(sphere);
  try {
    MeasureEta(s);
    ADD_FAILURE() << "a sphere has no 2-D counterpart";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("objects[0].shape"), std::string::npos) << e.what();
  }
  s.objects.clear();
  s.robot.present = false;
  EXPECT_THROW(MeasureEta(s), InputError);
}

}  // namespace
}  // namespace efish::studies
