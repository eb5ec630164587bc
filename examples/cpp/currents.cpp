// The electric sense in a few lines: a tank with one insulating cylinder, the Electro-AmphiBot
// at a pose, the five electrode currents. Then the same with the cylinder moved away: the
// relative change of each current is what the robot senses.
#include <cstdio>

#include "efish/electric/bem2d_model.h"

int main() {
  using namespace efish;
  model::Scene scene;  // water of 0.04 S/m
  scene.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(2.0, 1.5));
  const electric::RobotPose pose{Pose2{Vec2(-0.2, 0.0), 0.0}, {0.0, 0.0}};
  electric::Bem2dModel::Options options;  // default element sizes and eta, the step solver
  double without[5];
  {
    electric::Bem2dModel model(scene, model::RobotGeometry{}, options);
    const electric::ElectricSolution s = model.Solve(pose);
    for (int i = 0; i < 5; ++i) without[i] = s.currents_A[i];
  }
  scene.objects.push_back({"cylinder", model::Shape::Circle(Vec2(-0.27, -0.09), 0.04)});
  electric::Bem2dModel model(scene, model::RobotGeometry{}, options);
  model.Check(pose);  // the robot must not cross the scene
  const electric::ElectricSolution s = model.Solve(pose);
  std::printf("electrode  current [uA]  change due to the cylinder [%%]\n");
  for (int i = 0; i < 5; ++i) {
    std::printf("e%d  %12.3f  %8.3f\n", i + 1, 1e6 * s.currents_A[i],
                100.0 * (s.currents_A[i] - without[i]) / without[i]);
  }
  std::printf("elements %d, conservation residual %.3g A\n", s.elements, s.conservation_residual_A);
  return 0;
}
