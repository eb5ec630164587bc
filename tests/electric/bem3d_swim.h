// The 3-D model's test fixtures shared by test_bem3d_model.cpp (unit) and test_bem3d_swim.cpp
// (label validation): the coarse mesh, a small tank, and the compressed step along a swim
// against the dense step solver.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "efish/electric/bem3d_model.h"

namespace efish {

inline electric::Meshing3 Coarse() {
  electric::Meshing3 m;
  m.robot_element_m = 0.012;
  m.tank_element_m = 0.25;
  m.tank_focus_element_m = 0.06;
  return m;
}

// A 1 x 0.6 x 0.2 m tank and the robot's axis 8 cm above its floor, on the coarse mesh.
inline model::Scene SmallTank() {
  model::Scene scene;
  scene.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(1.0, 0.6));
  return scene;
}
inline electric::Bem3dModel::Options SmallTankOptions() {
  electric::Bem3dModel::Options o;
  o.meshing = Coarse();
  o.depth_m = 0.2;
  o.axis_height_m = 0.08;
  return o;
}

// Step k of a swim at 20 Hz in the small tank: the nose advancing 4 mm a step, the body
// undulating at 0.8 Hz.
inline electric::RobotPose SwimPose(int k) {
  const double t = 0.05 * k, w = 2 * kPi * 0.8;
  return {Pose2{Vec2(-0.25 + 0.004 * k, 0.01 * std::sin(w * t)), 0.1 * std::sin(w * t)},
          {0.35 * std::sin(w * t), 0.35 * std::sin(w * t - 1.2)}};
}

// The compressed step along `steps` steps of a swim at 20 Hz (the nose advancing, the body
// undulating): every step within 1e-6 of the dense step solver (itself the dense solve to
// round-off), each from the last step's unknowns.
inline void SwimAgainstTheDenseStep(int steps) {
  const model::Scene scene = SmallTank();
  electric::Bem3dModel::Options o = SmallTankOptions();
  o.meshing.robot_element_m = 0.03;  // ~1.6k triangles in all
  o.meshing.electrode_element_m = 0.01;
  o.method = electric::Bem3dModel::Method::kStep;
  electric::Bem3dModel dense(scene, model::RobotGeometry{}, o);
  o.method = electric::Bem3dModel::Method::kCompressed;
  electric::Bem3dModel compressed(scene, model::RobotGeometry{}, o);
  double worst = 0.0;
  int elements_min = 1 << 30, elements_max = 0;
  for (int k = 0; k < steps; ++k) {
    const electric::RobotPose pose = SwimPose(k);
    const electric::ElectricSolution a = dense.Solve(pose), c = compressed.Solve(pose);
    ASSERT_EQ(a.elements, c.elements);
    elements_min = std::min(elements_min, a.elements);
    elements_max = std::max(elements_max, a.elements);
    double err = 0.0;
    for (int i = 0; i < 5; ++i)
      err = std::max(err, std::abs(c.currents_A[i] / a.currents_A[i] - 1.0));
    worst = std::max(worst, err);
    ASSERT_LT(err, 1e-6) << "step " << k;
    ASSERT_TRUE(compressed.last_compressed_stats().converged) << k;
    if (k > 0) {
      EXPECT_LT(compressed.last_compressed_stats().initial_residual, 0.5) << k;  // zero: 1
    }
  }
  std::printf("%d steps, %d..%d triangles: worst current error %.2e\n", steps, elements_min,
              elements_max, worst);
}

}  // namespace efish
