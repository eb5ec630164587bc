// The 3-D electric model: the extruded robot is a closed surface with its electrodes on mesh
// edges, currents come out in amperes and conserve, the step path matches the dense one, and
// what the 3-D model does not hold is refused.
#include "efish/electric/bem3d_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "bem3d_swim.h"
#include "efish/bem3d/meshes.h"
#include "efish/bem3d/solver.h"
#include "efish/core/error.h"
#include "efish/electric/bem2d_model.h"
#include "efish/validation/bem3d_convergence.h"

namespace efish {
namespace {

TEST(RobotMesh3, IsClosedWithFifteenMillimetrePatches) {
  const model::RobotGeometry g;
  electric::Meshing3 patches = Coarse();
  patches.electrodes = electric::ElectrodeShape3::kPatch;
  for (const auto& q : {std::array<double, 2>{0.0, 0.0}, std::array<double, 2>{0.5, -0.4}}) {
    const bem3d::Mesh mesh =
        electric::BuildRobotMesh3(g, Pose2{Vec2(0.1, -0.2), 0.3}, q, 0.15, patches);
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

// The paper's electrodes: hemispheres of 15 mm diameter. The mesh is closed and consistently
// oriented at every element size; on the flat sides (e1, e3, e4, e5) every dome vertex lies on
// the sphere of radius 7.5 mm about its centre on the skin, and the dome's area converges to
// 2 pi a^2 at second order (an inscribed polyhedron); the nose's dome stands on the curved nose.
TEST(RobotMesh3, HemisphericalElectrodesAreClosedDomesOfTheirDiameter) {
  const model::RobotGeometry g;
  const double a = 0.0075, exact = 2 * kPi * a * a;
  std::vector<double> hs, errors;
  for (double h : {0.5 * kPi * a / 3, 0.5 * kPi * a / 6, 0.5 * kPi * a / 12}) {  // 3, 6, 12 rings
    electric::Meshing3 m = Coarse();
    m.electrode_element_m = h;
    for (const auto& q : {std::array<double, 2>{0.0, 0.0}, std::array<double, 2>{0.5, -0.4}}) {
      const Pose2 nose{Vec2(0.1, -0.2), 0.3};
      const bem3d::Mesh mesh = electric::BuildRobotMesh3(g, nose, q, 0.15, m);
      EXPECT_NO_THROW(bem3d::ValidateMesh(mesh)) << h;
      std::array<double, 5> area{};
      std::array<double, 5> radius_error{};
      // The centres: each electrode's place on the 2-D outline, at the axis height.
      const TaggedPolygon outline = model::RobotOutline(g, nose, q);
      std::array<Vec3, 5> centre{};
      for (int e = 0; e < 5; ++e) {
        double len = 0.0;
        Vec2 sum = Vec2::Zero();
        for (std::size_t i = 0; i < outline.size(); ++i) {
          if (outline.tags[i] != e + 1) continue;
          const double l = (outline.End(i) - outline.Start(i)).norm();
          sum += 0.5 * l * (outline.Start(i) + outline.End(i));
          len += l;
        }
        centre[e] = Vec3(sum.x() / len, sum.y() / len, 0.15);
      }
      for (int t = 0; t < mesh.size(); ++t) {
        const int e = mesh.triangles[t].bc.electrode;
        if (e < 0) continue;
        area[e] += mesh.FacetOf(t).area;
        for (int v : mesh.triangles[t].v) {
          radius_error[e] =
              std::max(radius_error[e], std::abs((mesh.vertices[v] - centre[e]).norm() - a));
        }
      }
      for (int e : {0, 2, 3, 4}) {
        EXPECT_LT(radius_error[e], 1e-9) << "e" << e + 1 << " h " << h;
        EXPECT_LT(area[e], exact) << "e" << e + 1;  // inscribed
      }
      EXPECT_NEAR(area[1] / exact, 1.0, 0.1) << h;  // the nose's dome on the curved nose
      if (q[0] == 0.0) {
        hs.push_back(h);
        errors.push_back(exact - area[0]);
      }
      std::printf(
          "h %.3f q1 %.1f: dome areas / 2 pi a^2 = %.4f %.4f %.4f %.4f %.4f (%d elements)\n", h,
          q[0], area[0] / exact, area[1] / exact, area[2] / exact, area[3] / exact, area[4] / exact,
          mesh.size());
    }
  }
  for (std::size_t i = 0; i + 1 < hs.size(); ++i) {
    const double p = std::log(errors[i] / errors[i + 1]) / std::log(hs[i] / hs[i + 1]);
    std::printf("dome area error order %.2f\n", p);
    EXPECT_GT(p, 1.9);
  }
}

// The head and the modules have rounded top and bottom edges (robot.body.edge_radius_m), the fin
// square ones. On the straight robot every vertex of the head's flat left side lies on its
// profile: the vertical side up to H/2 - r, then the quarter circle of radius r to the cap; the
// cap is the outline moved in by r; the fin's vertices keep its half thickness. With r = 0 the
// body is the plain extrusion. Mesh-closed at straight and bent joints, at each element size.
TEST(RobotMesh3, ModulesHaveRoundedEdgesAndTheFinSquareOnes) {
  model::RobotGeometry g;
  const double zc = 0.15, H2 = 0.5 * g.height_m, W2 = 0.5 * g.width_m;
  const Pose2 nose{Vec2(0.2, 0.0), 0.0};
  for (double r : {0.0, 0.005, 0.010, 0.017}) {
    g.edge_radius_m = r;
    for (double h : {0.008, 0.004}) {
      electric::Meshing3 m = Coarse();
      m.robot_element_m = h;
      for (const auto& q : {std::array<double, 2>{0.0, 0.0}, std::array<double, 2>{0.5, -0.4}}) {
        const bem3d::Mesh mesh = electric::BuildRobotMesh3(g, nose, q, zc, m);
        EXPECT_NO_THROW(bem3d::ValidateMesh(mesh)) << r << " " << h;
      }
      const bem3d::Mesh mesh = electric::BuildRobotMesh3(g, nose, {0.0, 0.0}, zc, m);
      int on_profile = 0, on_fillet = 0, on_fin = 0;
      double profile_error = 0.0, fin_error = 0.0, cap_width = 0.0;
      for (const Vec3& v : mesh.vertices) {
        const double s = nose.position.x() - v.x(), z = std::abs(v.z() - zc);  // behind the nose
        if (s > 0.09 && s < 0.14 && v.y() > 0) {  // the head's left side, clear of e1's square
          if (std::abs(z - H2) < 1e-12) cap_width = std::max(cap_width, v.y());
          if (std::abs(z - H2) < 1e-12 && v.y() < W2 - r - 1e-9) continue;  // inside the cap
          ++on_profile;
          double error = std::abs(v.y() - W2);
          if (z > H2 - r) {
            ++on_fillet;
            error = std::abs(std::hypot(v.y() - (W2 - r), z - (H2 - r)) - r);
          }
          profile_error = std::max(profile_error, error);
        }
        if (s > 0.365 && s < 0.385) {  // the fin, clear of e4 / e5's squares and of the tail end
          ++on_fin;
          if (z < H2 - 1e-12) fin_error = std::max(fin_error, std::abs(std::abs(v.y()) - 0.002));
        }
      }
      EXPECT_GT(on_profile, 10) << r << " " << h;
      EXPECT_EQ(on_fillet > 0, r > 0) << r << " " << h;
      EXPECT_LT(profile_error, 1e-12) << r << " " << h;
      EXPECT_NEAR(cap_width, W2 - r, 1e-12) << r << " " << h;
      EXPECT_GT(on_fin, 4) << r << " " << h;
      EXPECT_LT(fin_error, 1e-12) << r << " " << h;
    }
  }
  // Too round for the hemispheres' flat squares (1.5 a = 11.25 mm above and below the axis).
  g.edge_radius_m = 0.018;
  try {
    electric::BuildRobotMesh3(g, nose, {0.0, 0.0}, zc, Coarse());
    ADD_FAILURE() << "a radius that leaves 10.5 mm of flat side was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.body.edge_radius_m"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("electrode e1"), std::string::npos) << e.what();
  }
  g.edge_radius_m = 0.02;  // the nose's radius: the cap would vanish
  EXPECT_THROW(electric::BuildRobotMesh3(g, nose, {0.0, 0.0}, zc, Coarse()), InputError);
}

// Over the robot and electrode element sizes in use (the manufactured case's 15 mm robot
// elements, where an end of the square once snapped onto the rim and left zero-area triangles)
// no triangle of the sides and the electrodes is a sliver (measured: 4.8 degrees at worst, from
// the fans between a fine rim and a coarse square).
TEST(RobotMesh3, HemisphereMeshesHaveNoSlivers) {
  const model::RobotGeometry g;
  double worst = 180.0;
  for (double h : {0.015, 0.012, 0.010, 0.008, 0.0075, 0.006}) {
    for (double he : {0.005, 0.004, 0.00375, 0.0025, 0.002}) {
      electric::Meshing3 m;
      m.robot_element_m = h;
      m.electrode_element_m = he;
      for (const auto& q : {std::array<double, 2>{0.0, 0.0}, std::array<double, 2>{0.15, -0.1}}) {
        const bem3d::Mesh mesh =
            electric::BuildRobotMesh3(g, Pose2{Vec2(0.2, 0.0), 0.0}, q, 0.06, m);
        ASSERT_NO_THROW(bem3d::ValidateMesh(mesh)) << h << " " << he;
        for (int t = 0; t < mesh.size(); ++t) {
          if (mesh.triangles[t].bc.electrode < 0 && mesh.FacetOf(t).area > 0 &&
              std::abs(mesh.FacetOf(t).normal.z()) > 0.5)
            continue;  // the caps (ear-clipped and bisected, not this mesher's)
          const auto& v = mesh.triangles[t].v;
          for (int k = 0; k < 3; ++k) {
            const Vec3 a = mesh.vertices[v[k]], b = mesh.vertices[v[(k + 1) % 3]],
                       c = mesh.vertices[v[(k + 2) % 3]];
            const double cosine = (b - a).normalized().dot((c - a).normalized());
            worst = std::min(worst, std::acos(std::clamp(cosine, -1.0, 1.0)) * 180 / kPi);
          }
        }
      }
    }
  }
  std::printf("smallest angle on the sides and electrodes: %.2f deg\n", worst);
  EXPECT_GT(worst, 3.0);
}

TEST(Bem3dModel, UnboundedRobotHasThePapersSignsAndItsConstructiveZeroSum) {
  electric::Bem3dModel::Options o;
  o.meshing = Coarse();
  o.method = electric::Bem3dModel::Method::kDense;
  electric::Bem3dModel model(model::Scene{}, model::RobotGeometry{}, o);
  const electric::ElectricSolution s = model.Solve(electric::RobotPose{Pose2{}, {0, 0}});
  ASSERT_EQ(s.currents_A.size(), 5u);
  for (int i : {0, 1, 2}) EXPECT_GT(s.currents_A[i], 0.0) << i;  // -5 V measurement electrodes
  for (int i : {3, 4}) EXPECT_LT(s.currents_A[i], 0.0) << i;     // +5 V discharge electrodes
  double sum = 0.0, largest = 0.0;
  for (double I : s.currents_A) {
    sum += I;
    largest = std::max(largest, std::abs(I));
  }
  // Constructive: the solve's constraint row holds the sum at zero (bookkeeping, not physics;
  // TheConductanceMatrixIsReciprocal is the independent check).
  EXPECT_LT(std::abs(sum), 1e-10 * largest);
  EXPECT_LT(std::abs(s.conservation_residual_A), 1e-10 * largest);
  // Left and right mirror each other (to the caps' triangulation).
  EXPECT_NEAR(s.currents_A[0] / s.currents_A[2], 1.0, 0.02);
  EXPECT_NEAR(s.currents_A[3] / s.currents_A[4], 1.0, 0.02);
}

// Reciprocity, a property no step of the solve enforces: the conductance matrix G_ij (the current
// into electrode i with electrode j at 1 V and the others at 0 V) of any linear resistive medium
// is symmetric. The collocation BEM's matrix is not symmetric, so G's asymmetry is the
// discretisation's error: small, and falling as the mesh is refined. (The currents' sum, by
// contrast, is held at zero by the solve's own constraint row: the checks above that assert it
// test the bookkeeping only.) Fails if an electrode's current is read from another's triangles or
// scaled by its own area.
TEST(Bem3dModel, TheConductanceMatrixIsReciprocal) {
  auto asymmetry = [](double scale) {
    electric::Bem3dModel::Options o;
    o.meshing = Coarse();
    o.meshing.robot_element_m *= scale;
    o.meshing.electrode_element_m *= scale;
    o.method = electric::Bem3dModel::Method::kCompressed;  // its 1e-7 is far below the asymmetry
    std::array<std::array<double, 5>, 5> G{};
    int elements = 0;
    for (int j = 0; j < 5; ++j) {
      model::RobotGeometry g;
      for (int e = 0; e < 5; ++e) g.electrodes[e].potential_V = e == j ? 1.0 : 0.0;
      electric::Bem3dModel model(model::Scene{}, g, o);
      const electric::ElectricSolution s = model.Solve(electric::RobotPose{Pose2{}, {0.3, -0.2}});
      for (int i = 0; i < 5; ++i) G[i][j] = s.currents_A[i];
      elements = s.elements;
    }
    double worst = 0.0, largest = 0.0;
    for (int i = 0; i < 5; ++i) {
      largest = std::max(largest, std::abs(G[i][i]));
      for (int j = 0; j < i; ++j) worst = std::max(worst, std::abs(G[i][j] - G[j][i]));
    }
    std::printf("scale %.2f, %d triangles: |G_ij - G_ji| / max |G_ii| = %.3g (G_12 = %.4g A/V)\n",
                scale, elements, worst / largest, G[0][1]);
    return worst / largest;
  };
  const double coarse = asymmetry(1.0), fine = asymmetry(0.7);
  EXPECT_LT(coarse, 2e-4);  // measured 6.3e-5 at 4750 triangles, 3.2e-5 at 10736
  EXPECT_LT(fine, 0.7 * coarse);
}

TEST(Bem3dModel, StepAndCompressedMatchDenseInTheTank) {
  const model::Scene scene = SmallTank();
  electric::Bem3dModel::Options o = SmallTankOptions();
  o.method = electric::Bem3dModel::Method::kDense;
  electric::Bem3dModel dense(scene, model::RobotGeometry{}, o);
  o.method = electric::Bem3dModel::Method::kStep;
  electric::Bem3dModel step(scene, model::RobotGeometry{}, o);
  // The compressed solver at its default tolerance, and at 100 times it (which misses 1e-6:
  // the bound can fail).
  o.method = electric::Bem3dModel::Method::kCompressed;
  electric::Bem3dModel compressed(scene, model::RobotGeometry{}, o);
  o.compress.hmatrix.tolerance *= 100;
  electric::Bem3dModel loose(scene, model::RobotGeometry{}, o);
  double worst = 0.0, worst_loose = 0.0;
  for (int k = 0; k < 2; ++k) {
    const electric::RobotPose pose{Pose2{Vec2(0.1 + 0.05 * k, 0.02 * k), 0.2 * k}, {0.2 * k, -0.1}};
    const electric::ElectricSolution a = dense.Solve(pose), b = step.Solve(pose),
                                     c = compressed.Solve(pose);
    const electric::ElectricSolution d = loose.Solve(pose);
    ASSERT_EQ(a.elements, b.elements);
    ASSERT_EQ(a.elements, c.elements);
    for (int i = 0; i < 5; ++i) {
      EXPECT_NEAR(b.currents_A[i], a.currents_A[i], 1e-10 * std::abs(a.currents_A[i]));
      worst = std::max(worst, std::abs(c.currents_A[i] / a.currents_A[i] - 1.0));
      worst_loose = std::max(worst_loose, std::abs(d.currents_A[i] / a.currents_A[i] - 1.0));
    }
    // Constructive: the constraint row holds the sum (bookkeeping; reciprocity is the check).
    EXPECT_LT(std::abs(a.conservation_residual_A), 1e-10 * std::abs(a.currents_A[1]));
    EXPECT_TRUE(compressed.last_compressed_stats().converged);
    EXPECT_GT(compressed.last_compressed_stats().iterations, 0);
  }
  std::printf("compressed vs dense: %.2e (tolerance x100: %.2e)\n", worst, worst_loose);
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(worst_loose, 1e-6);
}

// The compressed step along the first 20 steps of the swim (the 100 steps: label validation,
// test_bem3d_swim.cpp).
TEST(Bem3dModel, CompressedStepFollowsTheDenseSolveAlongASwim) {
  SwimAgainstTheDenseStep(20);
}

// What the model draws for scene.json: the scene's outlines; after a solve with the robot, its
// 2-D outline at that pose too (what the 3-D surface is made from); after a solve without it, not.
TEST(Bem3dModel, LastOutlinesAddTheRobotAtTheLastPose) {
  electric::Bem3dModel::Options o = SmallTankOptions();
  o.meshing.robot_element_m = 0.03;
  o.meshing.electrode_element_m = 0.01;
  electric::Bem3dModel model(SmallTank(), model::RobotGeometry{}, o);
  ASSERT_EQ(model.Outlines().size(), 1u);
  EXPECT_EQ(model.LastOutlines().size(), 1u);
  const electric::RobotPose pose{Pose2{Vec2(0.15, 0.02), 0.2}, {0.3, -0.2}};
  model.Solve(pose);
  const std::vector<electric::SceneOutline> last = model.LastOutlines();
  ASSERT_EQ(last.size(), 2u);
  EXPECT_EQ(last[1].name, "robot");
  const TaggedPolygon outline =
      model::RobotOutline(model::RobotGeometry{}, pose.nose, pose.joints_rad);
  ASSERT_EQ(last[1].vertices_m.size(), outline.vertices.size());
  for (std::size_t k = 0; k < outline.vertices.size(); ++k)
    EXPECT_EQ(last[1].vertices_m[k], outline.vertices[k]) << k;
  model.Solve(std::nullopt);
  EXPECT_EQ(model.LastOutlines().size(), 1u);
}

TEST(Bem3dModel, RefusesWhatItDoesNotHold) {
  model::Scene scene;
  scene.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(1.0, 0.6));
  electric::Bem3dModel::Options o;
  o.meshing = Coarse();
  o.depth_m = 0.05;  // shallower than the body
  EXPECT_THROW(electric::Bem3dModel(scene, model::RobotGeometry{}, o), InputError);
  o.depth_m = 0.3;
  // Columns that 3-D does not hold: a rectangle, a finite conductor, one in unbounded water.
  scene.objects.push_back({"A",
                           model::Shape::Rectangle(Vec2(0.2, 0.1), Vec2(0.05, 0.05)),
                           model::Material::kInsulating,
                           0.0,
                           {},
                           {}});
  EXPECT_THROW(electric::Bem3dModel(scene, model::RobotGeometry{}, o), InputError);
  scene.objects[0] = {
      "A", model::Shape::Circle(Vec2(0.2, 0.1), 0.05), model::Material::kFiniteConductor, 0.1, {},
      {}};
  EXPECT_THROW(electric::Bem3dModel(scene, model::RobotGeometry{}, o), InputError);
  scene.objects[0].material = model::Material::kInsulating;
  EXPECT_THROW(
      electric::Bem3dModel(model::Scene{{}, {}, scene.objects, {}}, model::RobotGeometry{}, o),
      InputError);
  // A sphere through the floor, and a free-standing electrode without a height.
  scene.objects[0].sphere_z_m = 0.03;
  EXPECT_THROW(electric::Bem3dModel(scene, model::RobotGeometry{}, o), InputError);
  scene.objects.clear();
  scene.electrodes.push_back({"a", Vec2(0.3, 0.1), 0.01, 1.0, {}});
  EXPECT_THROW(electric::Bem3dModel(scene, model::RobotGeometry{}, o), InputError);
  scene.electrodes.clear();
  scene.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(1.0, 0.6), 0.3);  // not axis-aligned
  EXPECT_THROW(electric::Bem3dModel(scene, model::RobotGeometry{}, o), InputError);
  scene.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(1.0, 0.6));
  electric::Bem3dModel model(scene, model::RobotGeometry{}, o);
  EXPECT_THROW(model.Check(electric::RobotPose{Pose2{Vec2(0.52, 0.0), 0.0}, {0, 0}}),
               InputError);  // nose out
  EXPECT_THROW(model.Check(electric::RobotPose{Pose2{Vec2(0.0, 0.29), 0.0}, {0, 0}}),
               InputError);  // side
  EXPECT_NO_THROW(model.Check(electric::RobotPose{Pose2{Vec2(0.2, 0.0), 0.0}, {0, 0}}));
  // The skin 4 mm from the wall, the left electrode's hemisphere (7.5 mm) through it.
  const electric::RobotPose near_wall{Pose2{Vec2(0.0, 0.276), 0.0}, {0, 0}};
  try {
    model.Check(near_wall);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "robot: electrode e1 (a hemisphere) reaches out of the tank");
  }
  o.meshing.electrodes = electric::ElectrodeShape3::kPatch;  // flat patches: the skin alone counts
  EXPECT_NO_THROW(electric::Bem3dModel(scene, model::RobotGeometry{}, o).Check(near_wall));
}

// Objects near the left electrode e1, against the 2-D model with the same objects: an insulating
// column lowers I1 and a conducting one raises it, in 3-D as in 2-D; a sphere of the same radius
// at the axis height changes I1 the same way but less (it fills less of the water column); the
// robot overlapping a column is refused.
TEST(Bem3dModel, ObjectsChangeTheCurrentsAsIn2d) {
  const electric::RobotPose pose{Pose2{Vec2(0.1, 0.0), 0.0}, {0, 0}};
  const Vec2 at(0.0, 0.09);  // beside e1, 4 cm from the skin
  model::Scene scene;
  scene.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(1.0, 0.6));
  electric::Bem3dModel::Options o;
  o.meshing = Coarse();
  o.meshing.object_element_m = 0.015;
  o.depth_m = 0.2;
  o.axis_height_m = 0.1;
  electric::Bem2dModel::Options o2;
  o2.meshing.scene_element_m = 0.02;
  o2.meshing.robot_element_m = 0.006;
  o2.method = electric::Bem2dModel::Method::kDense;
  auto change = [&](std::optional<model::SceneObject> object, bool three) {
    model::Scene s = scene;
    if (object) s.objects.push_back(*object);
    double base = 0.0, with = 0.0;
    for (int k = 0; k < 2; ++k) {
      model::Scene sk = k ? s : scene;
      std::unique_ptr<electric::ElectricModel> model;
      if (three)
        model = std::make_unique<electric::Bem3dModel>(sk, model::RobotGeometry{}, o);
      else
        model = std::make_unique<electric::Bem2dModel>(sk, model::RobotGeometry{}, o2);
      model->Check(pose);
      const electric::ElectricSolution sol = model->Solve(pose);
      if (three) {
        double largest = 0.0;
        for (double I : sol.currents_A) largest = std::max(largest, std::abs(I));
        // Constructive: the constraint row holds the sum (bookkeeping, not physics).
        EXPECT_LT(std::abs(sol.conservation_residual_A), 1e-10 * largest);
      }
      (k ? with : base) = sol.currents_A[0];
    }
    return with / base - 1.0;
  };
  const model::SceneObject insulating{
      "A", model::Shape::Circle(at, 0.03), model::Material::kInsulating, 0.0, {}, {}};
  model::SceneObject conducting = insulating;
  conducting.material = model::Material::kPerfectConductor;
  model::SceneObject sphere = insulating;
  sphere.sphere_z_m = 0.1;
  const double ins3 = change(insulating, true), ins2 = change(insulating, false);
  const double con3 = change(conducting, true), con2 = change(conducting, false);
  const double sph3 = change(sphere, true);
  std::printf(
      "dI1/I1: insulating column 3-D %.4f 2-D %.4f, conducting 3-D %.4f 2-D %.4f, "
      "insulating sphere 3-D %.4f\n",
      ins3, ins2, con3, con2, sph3);
  EXPECT_LT(ins3, 0.0);
  EXPECT_LT(ins2, 0.0);
  EXPECT_GT(con3, 0.0);
  EXPECT_GT(con2, 0.0);
  EXPECT_LT(sph3, 0.0);
  EXPECT_LT(std::abs(sph3), std::abs(ins3));
  scene.objects.push_back(insulating);
  electric::Bem3dModel model(scene, model::RobotGeometry{}, o);
  EXPECT_THROW(model.Check(electric::RobotPose{Pose2{Vec2(0.05, 0.08), 0.0}, {0, 0}}), InputError);
  scene.objects[0].sphere_z_m = 0.16;  // above the body (its top at 0.1 + 0.0275)
  electric::Bem3dModel above(scene, model::RobotGeometry{}, o);
  EXPECT_NO_THROW(above.Check(electric::RobotPose{Pose2{Vec2(0.05, 0.08), 0.0}, {0, 0}}));
}

// Two free-standing sphere electrodes in unbounded water, without the robot: their currents are
// equal and opposite and match the bispherical series.
TEST(Bem3dModel, FreeStandingSphereElectrodesMatchTheBisphericalSeries) {
  model::Scene scene;
  const double a = 0.01, d = 0.05;
  scene.electrodes.push_back({"a", Vec2(-0.5 * d, 0.0), a, 1.0, 0.0});
  scene.electrodes.push_back({"b", Vec2(0.5 * d, 0.0), a, -1.0, 0.0});
  electric::Bem3dModel::Options o;
  o.meshing.object_element_m = 0.0015;
  o.method = electric::Bem3dModel::Method::kDense;
  electric::Bem3dModel model(scene, std::nullopt, o);
  const electric::ElectricSolution s = model.Solve(std::nullopt);
  ASSERT_EQ(s.currents_A.size(), 7u);  // ids after the robot's five
  const double exact = validation::TwoSpheresCurrent(a, d, 1.0, scene.conductivity_S_m);
  EXPECT_NEAR(s.currents_A[6], -s.currents_A[5], 1e-10 * exact);
  EXPECT_NEAR(s.currents_A[6] / exact, 1.0, 0.01) << s.currents_A[6] << " vs " << exact;
}

// The prism limit, where eta is known exactly: two electrode columns through the whole water
// column of a box tank (insulating floor and surface) make a z-independent field, so the 3-D
// currents are the 2-D currents per metre (two circles in the same rectangle) times the depth.
// Independent meshes and solvers: 2-D segments against 3-D triangles.
TEST(Bem3dModel, ColumnsThroughTheWaterColumnGiveEtaEqualToTheDepth) {
  const double depth = 0.06, r = 0.02, gamma = model::kWaterConductivity_S_m;
  model::Scene scene;
  scene.tank = model::Shape::Rectangle(Vec2::Zero(), Vec2(0.6, 0.4));
  scene.electrodes.push_back({"a", Vec2(-0.1, 0.03), r, 1.0, {}});
  scene.electrodes.push_back({"b", Vec2(0.12, -0.02), r, -1.0, {}});
  electric::Bem2dModel::Options o2;
  o2.meshing.scene_element_m = 0.004;
  o2.eta_m = 1.0;  // per metre
  o2.method = electric::Bem2dModel::Method::kDense;
  const electric::ElectricSolution two =
      electric::Bem2dModel(scene, std::nullopt, o2).Solve(std::nullopt);
  bem3d::BoxSurface box;
  box.lo = Vec3(-0.3, -0.2, 0.0);
  box.hi = Vec3(0.3, 0.2, depth);
  box.element_m = 0.04;
  box.focus = Vec3(0.0, 0.0, 0.5 * depth);
  box.focus_element_m = 0.012;
  box.bc = [](const Vec3&, const Vec3&) { return bem3d::ElementBc{bem3d::Bc::kNeumann, 0.0, -1}; };
  for (int i = 0; i < 2; ++i) {
    bem3d::BoxSurface::Column c;
    c.center = scene.electrodes[i].center;
    c.radius = r;
    c.element_m = 0.005;
    c.bc = bem3d::ElementBc{bem3d::Bc::kDirichlet, scene.electrodes[i].potential_V, i};
    box.columns.push_back(c);
  }
  bem3d::Mesh mesh;
  bem3d::AddBox(mesh, box);
  const auto I3 = bem3d::ElectrodeCurrents(mesh, bem3d::SolveDense(mesh), gamma);
  for (int i = 0; i < 2; ++i) {
    const double eta = I3[i] / two.currents_A[5 + i];
    EXPECT_NEAR(eta / depth, 1.0, 0.01) << "electrode " << i << ": eta " << eta;
  }
  std::printf("prism limit: eta / depth = %.5f (%d triangles, %d segments)\n",
              I3[0] / two.currents_A[5] / depth, mesh.size(), two.elements);
}

}  // namespace
// Every pose a closed loop can command (curvature up to 60 deg plus the 25 deg amplitude: joints
// up to 85 deg, the body folded to 170 deg) meshes: the free-space table of the default scenario
// solves them all. The robot's rounded edges (10 mm) were refused at some of them ("the outline
// moved in by it is not simple").
TEST(RobotMesh3, MeshesAtEveryPoseTheLoopCanCommand) {
  const model::RobotGeometry g;
  const electric::Meshing3 m = Coarse();
  int failures = 0;
  std::string first;
  for (int a = -85; a <= 85; a += 5) {
    for (int b = -85; b <= 85; b += 5) {
      try {
        const bem3d::Mesh mesh =
            electric::BuildRobotMesh3(g, Pose2{}, {DegToRad(a), DegToRad(b)}, 0.15, m);
        bem3d::ValidateMesh(mesh);
      } catch (const std::exception& e) {
        if (failures++ == 0) first = std::to_string(a) + ", " + std::to_string(b) + ": " + e.what();
      }
    }
  }
  EXPECT_EQ(failures, 0) << "first: " << first;
}

}  // namespace efish
