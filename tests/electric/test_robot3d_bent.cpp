// The bent 3-D robot mesh (docs/bem3d.md "One robot mesh for every pose"): the straight pose is
// the re-meshed robot's, the links outside the bend zones follow the joints' kinematics (their
// electrodes where the re-meshed robot puts them), the surface stays closed and oriented, and
// the compressed step that keeps the links' own layers follows the dense step solver.
#include "efish/electric/robot3d_bent.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "bem3d_swim.h"
#include "efish/core/error.h"

namespace efish {
namespace {

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The mean centroid of electrode e's triangles.
Vec3 ElectrodeCentre(const bem3d::Mesh& mesh, int e) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (int m = 0; m < mesh.size(); ++m)
    if (mesh.triangles[m].bc.type == bem3d::Bc::kDirichlet && mesh.triangles[m].bc.electrode == e) {
      sum += mesh.FacetOf(m).centroid;
      ++n;
    }
  return sum / n;
}

TEST(BentRobotMesh3, TheStraightPoseIsTheRemeshedRobot) {
  const electric::Meshing3 m = Coarse();
  const electric::BentRobotMesh3 bent(model::RobotGeometry{}, 0.1, m);
  const bem3d::Mesh a = bent.At(Pose2{Vec2::Zero(), 0.0}, {0.0, 0.0});
  const bem3d::Mesh b =
      electric::BuildRobotMesh3(model::RobotGeometry{}, Pose2{Vec2::Zero(), 0.0}, {0, 0}, 0.1, m);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i) EXPECT_EQ(a.vertices[i], b.vertices[i]);
  // Moved and turned: its electrodes where the re-meshed robot puts them (whose triangulation
  // itself may differ a little with the heading).
  const Pose2 nose{Vec2(0.3, -0.2), 0.7};
  const bem3d::Mesh c = bent.At(nose, {0.0, 0.0});
  const bem3d::Mesh d = electric::BuildRobotMesh3(model::RobotGeometry{}, nose, {0, 0}, 0.1, m);
  for (int e = 0; e < 5; ++e)
    EXPECT_LT((ElectrodeCentre(c, e) - ElectrodeCentre(d, e)).norm(), 1e-9) << e;
  // Every triangle outside the zones is rigid with a link; some lie in the zones.
  int in_zones = 0;
  for (int l : bent.rigid_link()) in_zones += l < 0;
  EXPECT_GT(in_zones, 0);
  EXPECT_LT(in_zones, a.size() / 2);
}

TEST(BentRobotMesh3, BentPosesAreClosedSurfacesWithTheLinksWhereTheKinematicsPutThem) {
  const electric::Meshing3 m = Coarse();
  const electric::BentRobotMesh3 bent(model::RobotGeometry{}, 0.1, m);
  const Pose2 nose{Vec2(0.1, 0.05), -0.4};
  for (const std::array<double, 2> q :
       {std::array<double, 2>{0.35, -0.3}, {-1.2, 0.9}, {kPi / 2, kPi / 2}}) {
    const bem3d::Mesh a = bent.At(nose, q);
    EXPECT_NO_THROW(bem3d::ValidateMesh(a)) << q[0] << " " << q[1];
    const bem3d::Mesh b = electric::BuildRobotMesh3(model::RobotGeometry{}, nose, q, 0.1, m);
    for (int e = 0; e < 5; ++e)
      EXPECT_LT((ElectrodeCentre(a, e) - ElectrodeCentre(b, e)).norm(), 1e-9)
          << "electrode e" << e + 1 << " at q = " << q[0] << ", " << q[1];
    // Each link's triangles moved rigidly: their vertices' distances to the link's first one
    // are the straight robot's.
    const bem3d::Mesh s = bent.At(nose, {0.0, 0.0});
    for (int link = 0; link < 3; ++link) {
      int first = -1;
      double worst = 0.0;
      for (int t = 0; t < a.size(); ++t) {
        if (bent.rigid_link()[t] != link) continue;
        const int v = a.triangles[t].v[0];
        if (first < 0) first = v;
        worst = std::max(worst, std::abs((a.vertices[v] - a.vertices[first]).norm() -
                                         (s.vertices[v] - s.vertices[first]).norm()));
      }
      ASSERT_GE(first, 0);
      EXPECT_LT(worst, 1e-12) << "link " << link;
    }
  }
}

TEST(BentRobotMesh3, ZonesThatDoNotFitAndASqueezedJointAreOneClearError) {
  const electric::Meshing3 m = Coarse();
  EXPECT_NE(MessageOf([&] {
              electric::BentRobotMesh3(model::RobotGeometry{}, 0.1, m, 0.05);
            }).find("overlap each other"),
            std::string::npos);
  model::RobotGeometry g;
  g.electrodes[3].arclength_m = 0.275;  // e4 beside joint 2's zone
  EXPECT_NE(MessageOf([&] { electric::BentRobotMesh3(g, 0.1, m); }).find("reach electrode e4"),
            std::string::npos);
  const electric::BentRobotMesh3 narrow(model::RobotGeometry{}, 0.1, m, 0.016);
  EXPECT_NO_THROW(narrow.At(Pose2{}, {0.3, 0.0}));
  const std::string squeezed = MessageOf([&] { narrow.At(Pose2{}, {kPi / 2, 0.0}); });
  EXPECT_NE(squeezed.find("joint angle q1 = 90 deg squeezes"), std::string::npos) << squeezed;
  // Through the model: the key named.
  electric::Bem3dModel::Options o = SmallTankOptions();
  o.bent_robot = true;
  EXPECT_NE(MessageOf([&] {
              electric::Bem3dModel(SmallTank(), g, o);
            }).find("electric.mesh_3d.robot_mesh = bent: "),
            std::string::npos);
  // A pose the bent mesh cannot take: the key and the other choice named, at the check and at
  // the solve.
  o = SmallTankOptions();
  o.bent_robot = true;
  electric::Bem3dModel model(SmallTank(), model::RobotGeometry{}, o);
  const electric::RobotPose folded{Pose2{Vec2(0.2, 0.0), 0.0}, {1.8, 0.0}};  // 103 degrees
  for (const std::string& message :
       {MessageOf([&] { model.Check(folded); }), MessageOf([&] { model.Solve(folded); })}) {
    EXPECT_NE(message.find("electric.mesh_3d.robot_mesh = bent: "), std::string::npos) << message;
    EXPECT_NE(message.find("squeezes"), std::string::npos) << message;
    EXPECT_NE(message.find("robot_mesh: remesh"), std::string::npos) << message;
  }
}

// The compressed step on the bent robot, keeping each link's own layers, against the dense
// step solver of the same meshes along a swim, an insulating sphere beside the path: within 1e-6
// at every step.
TEST(BentRobotMesh3, TheCompressedStepKeepingTheLinksFollowsTheDenseStep) {
  model::Scene scene = SmallTank();
  model::SceneObject sphere{
      "S", model::Shape::Circle(Vec2(-0.15, -0.13), 0.04), model::Material::kInsulating, 0.0, {},
      {}};
  sphere.sphere_z_m = 0.08;
  scene.objects.push_back(sphere);
  electric::Bem3dModel::Options o = SmallTankOptions();
  o.meshing.robot_element_m = 0.03;
  o.meshing.electrode_element_m = 0.01;
  o.bent_robot = true;
  o.method = electric::Bem3dModel::Method::kStep;
  electric::Bem3dModel dense(scene, model::RobotGeometry{}, o);
  o.method = electric::Bem3dModel::Method::kCompressed;
  electric::Bem3dModel compressed(scene, model::RobotGeometry{}, o);
  double worst = 0.0;
  for (int k = 0; k < 6; ++k) {
    const electric::RobotPose pose = SwimPose(k);
    const electric::ElectricSolution a = dense.Solve(pose), c = compressed.Solve(pose);
    ASSERT_EQ(a.elements, c.elements);
    double err = 0.0;
    for (int i = 0; i < 5; ++i)
      err = std::max(err, std::abs(c.currents_A[i] / a.currents_A[i] - 1.0));
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-6) << "step " << k;
    if (k > 0) {  // from the last step's unknowns (zero: 1)
      EXPECT_LT(compressed.last_compressed_stats().initial_residual, 0.5) << k;
    }
  }
  std::printf("bent robot, 6 steps: worst current error %.2e\n", worst);
}

}  // namespace
}  // namespace efish
