// The 3-D solver on spheres: meshes that are closed and face the right way, the boundary kinds,
// independence of the length unit. (The observed orders are in tests/validation.)
#include "efish/bem3d/solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "efish/bem3d/kernels.h"
#include "efish/bem3d/meshes.h"
#include "efish/bem3d/step_solver.h"
#include "efish/core/error.h"

namespace efish::bem3d {
namespace {

constexpr double kGamma = 0.04;

Mesh SphereElectrode(double radius, double volts, int rings, const Vec3& c = Vec3::Zero()) {
  Mesh mesh;
  RingSurface s = Sphere(c, radius, rings);
  s.bc = [volts](const Vec3&, double) { return ElementBc{Bc::kDirichlet, volts, 0}; };
  AddRingSurface(mesh, s);
  return mesh;
}

TEST(RingSurface, IsClosedFacesTheWaterAndPutsRimsOnRings) {
  Mesh mesh;
  RingSurface s = Sphere(Vec3(0.1, 0.0, -0.2), 0.05, 10);
  const double rim = 0.3;  // polar angle of an electrode's edge
  s.rims = {rim};
  s.bc = [rim](const Vec3&, double polar) {
    return polar < rim ? ElementBc{Bc::kDirichlet, 1.0, 0} : ElementBc{};
  };
  AddRingSurface(mesh, s);
  EXPECT_NO_THROW(ValidateMesh(mesh));
  // Every triangle lies on one side of the rim: the electrode's edge is on mesh edges.
  const Vec3 c(0.1, 0.0, -0.2);
  int cap = 0;
  for (const Triangle& t : mesh.triangles) {
    for (int v : t.v) {
      const double polar =
          std::acos(std::clamp((mesh.vertices[v] - c).normalized().z(), -1.0, 1.0));
      if (t.bc.electrode == 0) {
        EXPECT_LE(polar, rim + 1e-12);
      } else {
        EXPECT_GE(polar, rim - 1e-12);
      }
    }
    cap += t.bc.electrode == 0;
  }
  EXPECT_GT(cap, 0);
  // The flat facets' area tends to the sphere's at O(h^2).
  auto area_error = [](int rings) {
    Mesh m;
    AddRingSurface(m, Sphere(Vec3::Zero(), 1.0, rings));
    double total = 0.0;
    for (int t = 0; t < m.size(); ++t) total += m.FacetOf(t).area;
    return std::abs(total / (4 * kPi) - 1);
  };
  const double e1 = area_error(16), e2 = area_error(32);
  EXPECT_LT(e2, 0.02);
  EXPECT_GT(std::log2(e1 / e2), 1.8);
  // Broken meshes are refused with the reason.
  Mesh open = mesh;
  open.triangles.pop_back();
  --open.boundaries[0].count;
  EXPECT_THROW(ValidateMesh(open), InputError);
  Mesh flipped = mesh;
  std::swap(flipped.triangles[3].v[1], flipped.triangles[3].v[2]);
  EXPECT_THROW(ValidateMesh(flipped), InputError);
  Mesh inside_out = mesh;
  inside_out.boundaries[0].outer = true;  // a tank must face outward
  try {
    ValidateMesh(inside_out);
    ADD_FAILURE() << "an inward tank was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("face the wrong way"), std::string::npos) << e.what();
  }
}

TEST(SolveDense3, SphereElectrodeToInfinity) {
  const double a = 0.01, V = 2.0;
  const Mesh mesh = SphereElectrode(a, V, 16);
  SolveOptions o;
  o.infinity = Infinity::kGrounded;
  const Solution s = SolveDense(mesh, o);
  const double I = ElectrodeCurrents(mesh, s, kGamma)[0];
  // Out of the electrode at +2 V: the current into it is negative; I = 4 pi gamma a V.
  EXPECT_NEAR(-I / (4 * kPi * kGamma * a * V), 1.0, 0.01);
  // With zero total current instead, a lone electrode carries none and sits at infinity's
  // potential.
  const Solution z = SolveDense(mesh);
  EXPECT_NEAR(ElectrodeCurrents(mesh, z, kGamma)[0], 0.0, 1e-12);
  EXPECT_NEAR(z.constant, V, 1e-9);
}

TEST(SolveDense3, SameProblemInMetresAndMillimetres) {
  // Two electrodes, one at +1 V and one at -1 V, 3 cm apart.
  auto build = [](double unit) {
    Mesh m = SphereElectrode(0.01 / unit, 1.0, 10, Vec3(-0.015 / unit, 0, 0));
    Mesh b;
    RingSurface s = Sphere(Vec3(0.015 / unit, 0, 0), 0.01 / unit, 10);
    s.bc = [](const Vec3&, double) { return ElementBc{Bc::kDirichlet, -1.0, 1}; };
    AddRingSurface(b, s);
    Append(m, b);
    return m;
  };
  const Mesh metres = build(1.0), millimetres = build(1e-3);
  const auto Im = ElectrodeCurrents(metres, SolveDense(metres), kGamma);
  // gamma in S/mm: 1e-3 of its value in S/m.
  const auto Imm = ElectrodeCurrents(millimetres, SolveDense(millimetres), kGamma * 1e-3);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(Imm[i] / Im[i], 1.0, 1e-9);
  EXPECT_NEAR(Im[0] + Im[1], 0.0, 1e-12 * std::abs(Im[0]));
}

TEST(SolveDense3, FloatingConductorInAUniformFieldStaysAtZeroAndCarriesNoNetCurrent) {
  Mesh mesh;
  RingSurface s = Sphere(Vec3::Zero(), 0.05, 12);
  s.kind = BoundaryKind::kFloating;
  AddRingSurface(mesh, s);
  SolveOptions o;
  o.incident = [](const Vec3& x) { return -x.z(); };  // E0 = 1 V/m along +z
  const Solution sol = SolveDense(mesh, o);
  // Zero by symmetry; the ring mesh is symmetric under z -> -z only to within its zipper
  // pattern, so to O(h^2) of E0 a.
  EXPECT_NEAR(sol.floating_potential[0], 0.0, 1e-3 * 0.05);
  EXPECT_NEAR(BoundaryCurrent(mesh, sol, kGamma, 0), 0.0, 1e-15);
  // Each hemisphere carries 3 pi a^2 gamma E0 (in through one, out through the other).
  double lower = 0.0;
  for (int t = 0; t < mesh.size(); ++t) {
    const Facet f = mesh.FacetOf(t);
    if (f.centroid.z() < 0) lower -= kGamma * sol.q(t) * f.area;
  }
  EXPECT_NEAR(std::abs(lower) / (3 * kPi * 0.05 * 0.05 * kGamma), 1.0, 0.02);
}

// A manufactured solution in a closed tank: phi = sum_k s_k / (4 pi gamma |x - x_k|), one source
// inside a sphere electrode (phi imposed on it) and one outside the box tank (dphi/dn imposed on
// the walls, floor and surface). The sphere's current is minus the enclosed source, the walls'
// potential the formula's; both converge at second order, and the tank conserves current.
struct Manufactured {
  double current_error, potential_error, conservation;
};
Manufactured BoxWithSphere(double scale, bool conserve = true) {
  const Vec3 s1(0.02, -0.01, 0.11), s2(0.6, 0.25, 0.2);  // inside the sphere; outside the box
  const double q1 = 2e-3, q2 = -5e-3;
  auto phi = [&](const Vec3& x) {
    return q1 / (4 * kPi * kGamma * (x - s1).norm()) + q2 / (4 * kPi * kGamma * (x - s2).norm());
  };
  auto grad = [&](const Vec3& x) {
    const Vec3 a = x - s1, b = x - s2;
    return Vec3(-q1 * a / (4 * kPi * kGamma * std::pow(a.norm(), 3)) -
                q2 * b / (4 * kPi * kGamma * std::pow(b.norm(), 3)));
  };
  Mesh mesh;
  BoxSurface box;
  box.lo = Vec3(-0.2, -0.15, 0.0);
  box.hi = Vec3(0.2, 0.15, 0.2);
  box.element_m = 0.04 * scale;
  box.focus = Vec3(0.0, 0.0, 0.1);
  box.focus_element_m = 0.0;  // uniform
  box.bc = [&](const Vec3& c, const Vec3& n) {
    return ElementBc{Bc::kNeumann, grad(c).dot(n), -1};
  };
  AddBox(mesh, box);
  RingSurface sphere = Sphere(Vec3(0.0, 0.0, 0.1), 0.04, static_cast<int>(std::lround(8 / scale)));
  Mesh body;
  AddRingSurface(body, sphere);
  for (Triangle& t : body.triangles)
    t.bc = ElementBc{Bc::kDirichlet, phi(body.FacetOf(&t - &body.triangles[0]).centroid), 0};
  Append(mesh, body);
  ValidateMesh(mesh);
  SolveOptions options;
  options.conserve = conserve;
  const Solution sol = SolveDense(mesh, options);
  Manufactured r{};
  r.current_error = std::abs(ElectrodeCurrents(mesh, sol, kGamma)[0] + q1) / q1;
  double scale_phi = 0.0;
  for (int m = 0; m < mesh.boundaries[0].count; ++m) {
    const double exact = phi(mesh.FacetOf(m).centroid);
    scale_phi = std::max(scale_phi, std::abs(exact));
    r.potential_error = std::max(r.potential_error, std::abs(sol.phi(m) - exact));
  }
  r.potential_error /= scale_phi;
  r.conservation = std::abs(ConservationResidual(mesh, sol, kGamma)) / q1;
  return r;
}

TEST(SolveDense3, ManufacturedSolutionInABoxTank) {
  const Manufactured coarse = BoxWithSphere(1.0), fine = BoxWithSphere(0.5);
  // The electrode's current converges at second order (measured 1.94: 2.5e-3 -> 6.6e-4) ...
  EXPECT_GT(std::log2(coarse.current_error / fine.current_error), 1.9)
      << coarse.current_error << " -> " << fine.current_error;
  EXPECT_LT(fine.current_error, 1e-3);
  // ... the walls' pointwise potential more slowly (measured 1.19: 2.5e-2 -> 1.1e-2; docs) ...
  EXPECT_LT(fine.potential_error, 0.6 * coarse.potential_error);
  // ... and the tank conserves current to round-off (enforced; without it 7.6e-4 of the current).
  EXPECT_LT(fine.conservation, 1e-12);
  const Manufactured loose = BoxWithSphere(0.5, false);
  EXPECT_GT(loose.conservation, 1e-5);
}

TEST(BoxSurface, IsAClosedTankGradedTowardItsFocus) {
  const auto x = GradedAxis(-1.0, 1.0, 0.3, 0.2, 0.02, 10.0);
  EXPECT_EQ(x.front(), -1.0);
  EXPECT_EQ(x.back(), 1.0);
  double smallest = 1.0, largest = 0.0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    ASSERT_GT(x[i + 1], x[i]);
    smallest = std::min(smallest, x[i + 1] - x[i]);
    largest = std::max(largest, x[i + 1] - x[i]);
  }
  EXPECT_LT(smallest, 0.03);
  EXPECT_LT(largest, 0.25);
  Mesh mesh;
  BoxSurface box;
  box.focus_element_m = 0.05;
  box.element_m = 0.2;
  AddBox(mesh, box);
  EXPECT_NO_THROW(ValidateMesh(mesh));
}

// A tank with two columns from the floor to the lid: the floor and lid have holes, the sides
// close them. The mesh is closed and faces out of the water, so the double layer of the whole
// surface is -1 at any point of the water, -1/2 at a centroid (exact for flat triangles) and 0
// inside a column: a gap, a flipped triangle or an overlap breaks these.
BoxSurface TankWithColumns(double scale) {
  BoxSurface box;
  box.lo = Vec3(-0.5, -0.3, 0.0);
  box.hi = Vec3(0.5, 0.3, 0.2);
  box.element_m = 0.12 * scale;
  box.focus = Vec3(-0.2, 0.0, 0.1);
  box.focus_element_m = 0.04 * scale;
  for (int c = 0; c < 2; ++c) {
    BoxSurface::Column col;
    col.center = c ? Vec2(0.22, -0.05) : Vec2(-0.1, 0.12);
    col.radius = c ? 0.05 : 0.03;
    col.element_m = 0.015 * scale;
    col.name = c ? "B" : "A";
    if (c) col.kind = BoundaryKind::kFloating;
    box.columns.push_back(col);
  }
  return box;
}

double DoubleLayerOfAll(const Mesh& mesh, const Vec3& x, int skip = -1) {
  double sum = 0.0;
  for (int m = 0; m < mesh.size(); ++m) {
    if (m != skip) sum += TriangleLayers(x, mesh.FacetOf(m).p).dbl;
  }
  return sum;
}

TEST(BoxSurface, ColumnsCutTheFloorAndTheLidAndCloseTheWater) {
  Mesh mesh;
  AddBox(mesh, TankWithColumns(1.0));
  ASSERT_EQ(mesh.boundaries.size(), 3u);
  EXPECT_TRUE(mesh.boundaries[1].on_tank && mesh.boundaries[2].on_tank);
  EXPECT_EQ(mesh.boundaries[2].kind, BoundaryKind::kFloating);
  ASSERT_NO_THROW(ValidateMesh(mesh));
  for (const Vec3& x : {Vec3(0.0, 0.0, 0.1), Vec3(-0.1, 0.165, 0.03), Vec3(0.28, -0.05, 0.19)})
    EXPECT_NEAR(DoubleLayerOfAll(mesh, x), -1.0, 1e-10) << x.transpose();
  for (const Vec3& x : {Vec3(-0.1, 0.12, 0.1), Vec3(0.25, -0.04, 0.01)})
    EXPECT_NEAR(DoubleLayerOfAll(mesh, x), 0.0, 1e-10) << x.transpose();
  for (int m = 0; m < mesh.size(); m += 97)
    EXPECT_NEAR(DoubleLayerOfAll(mesh, mesh.FacetOf(m).centroid, m), -0.5, 1e-10) << m;
  // The sides are the columns' cylinders: every vertex at the radius.
  for (int b : {1, 2}) {
    const BoxSurface::Column col = TankWithColumns(1.0).columns[b - 1];
    double area = 0.0;
    for (int t = mesh.boundaries[b].first; t < mesh.boundaries[b].first + mesh.boundaries[b].count;
         ++t) {
      area += mesh.FacetOf(t).area;
      for (int v : mesh.triangles[t].v) {
        const Vec3& p = mesh.vertices[v];
        EXPECT_NEAR(std::hypot(p.x() - col.center.x(), p.y() - col.center.y()), col.radius, 1e-12);
      }
    }
    EXPECT_NEAR(area / (2 * kPi * col.radius * 0.2), 1.0, 0.03);  // chords
  }
  // Without its side the tank is open.
  mesh.boundaries[1].on_tank = false;
  EXPECT_THROW(ValidateMesh(mesh), InputError);
}

TEST(BoxSurface, ColumnsTooCloseToAWallOrEachOtherAreRefused) {
  BoxSurface box = TankWithColumns(1.0);
  box.columns[1].center = Vec2(0.47, 0.0);
  Mesh a;
  EXPECT_THROW(AddBox(a, box), InputError);
  box = TankWithColumns(1.0);
  box.columns[1].center = Vec2(-0.02, 0.12);
  Mesh b;
  EXPECT_THROW(AddBox(b, box), InputError);
}

// A manufactured solution with a column: a source on the column's axis inside it and one on the
// same axis above the lid; the column's side is at the exact potential (an electrode), the rest
// of the tank gets the exact flux. The side's current is known in closed form from the solid
// angles of the two end disks, Omega = 2 pi (1 - h / sqrt(h^2 + R^2)) seen from the axis.
double ColumnCurrentError(double scale) {
  const Vec2 c(0.1, 0.05);
  const double R = 0.05, depth = 0.2;
  const Vec3 s1(c.x(), c.y(), 0.07), s2(c.x(), c.y(), 0.32);
  const double q1 = 2e-3, q2 = -5e-3;
  auto phi = [&](const Vec3& x) {
    return q1 / (4 * kPi * kGamma * (x - s1).norm()) + q2 / (4 * kPi * kGamma * (x - s2).norm());
  };
  auto grad = [&](const Vec3& x) {
    const Vec3 a = x - s1, b = x - s2;
    return Vec3(-q1 * a / (4 * kPi * kGamma * std::pow(a.norm(), 3)) -
                q2 * b / (4 * kPi * kGamma * std::pow(b.norm(), 3)));
  };
  auto disk = [&](double h) { return 2 * kPi * (1 - h / std::hypot(h, R)); };
  // Outward fractions through the side: all of s1 but its two disks; for s2 (outside, above)
  // what enters by the top leaves by the side and the bottom.
  const double side1 = 1 - (disk(s1.z()) + disk(depth - s1.z())) / (4 * kPi);
  const double side2 = (disk(s2.z() - depth) - disk(s2.z())) / (4 * kPi);
  const double exact = -(q1 * side1 + q2 * side2);
  BoxSurface box;
  box.lo = Vec3(-0.2, -0.15, 0.0);
  box.hi = Vec3(0.3, 0.2, depth);
  box.element_m = 0.04 * scale;
  box.bc = [&](const Vec3& x, const Vec3& n) {
    return ElementBc{Bc::kNeumann, grad(x).dot(n), -1};
  };
  BoxSurface::Column col;
  col.center = c;
  col.radius = R;
  col.element_m = 0.02 * scale;
  box.columns.push_back(col);
  Mesh mesh;
  AddBox(mesh, box);
  for (int t = mesh.boundaries[1].first; t < mesh.size(); ++t)
    mesh.triangles[t].bc = ElementBc{Bc::kDirichlet, phi(mesh.FacetOf(t).centroid), 0};
  ValidateMesh(mesh);
  const Solution sol = SolveDense(mesh);
  return std::abs(ElectrodeCurrents(mesh, sol, kGamma)[0] - exact) / std::abs(exact);
}

TEST(SolveDense3, ManufacturedSolutionWithAColumn) {
  const double e1 = ColumnCurrentError(1.0), e2 = ColumnCurrentError(0.5);
  std::printf("column current error %.3e -> %.3e, order %.2f\n", e1, e2, std::log2(e1 / e2));
  EXPECT_GT(std::log2(e1 / e2), 1.9) << e1 << " -> " << e2;
}

// The step solver (scene factored once, Schur complement on the robot) against the dense solve
// of the same combined mesh, as a "robot" of two sphere electrodes moves: in a closed insulating
// tank (its scene block singular) with a floating and a conductive object, and in unbounded
// water with an insulating object.
Mesh TwoElectrodeRobot(const Vec3& at) {
  Mesh robot;
  for (int i = 0; i < 2; ++i) {
    RingSurface s = Sphere(at + Vec3(i ? 0.03 : -0.03, 0, 0), 0.01, 6);
    const double v = i ? 5.0 : -5.0;
    s.bc = [v, i](const Vec3&, double) { return ElementBc{Bc::kDirichlet, v, i}; };
    s.name = i ? "e2" : "e1";
    AddRingSurface(robot, s);
  }
  return robot;
}

TEST(StepSolver, MatchesTheDenseSolveAsTheRobotMoves) {
  for (const bool tank : {true, false}) {
    Mesh scene;
    if (tank) {
      BoxSurface box;
      box.lo = Vec3(-0.2, -0.15, 0.0);
      box.hi = Vec3(0.2, 0.15, 0.15);
      box.element_m = 0.05;
      AddBox(scene, box);
    }
    RingSurface conductor = Sphere(Vec3(0.08, 0.06, 0.07), 0.025, 6);
    conductor.kind = tank ? BoundaryKind::kFloating : BoundaryKind::kMixed;
    AddRingSurface(scene, conductor);
    RingSurface body = Sphere(Vec3(-0.09, -0.05, 0.08), 0.02, 6);
    body.kind = BoundaryKind::kTransmission;
    body.conductivity_ratio = 3.0;
    AddRingSurface(scene, body);
    StepSolver step(scene);
    for (int k = 0; k < 3; ++k) {
      const Mesh robot = TwoElectrodeRobot(Vec3(-0.02 + 0.02 * k, 0.01 * k, 0.075));
      const Solution fast = step.Solve(robot);
      Mesh all = scene;
      Append(all, robot);
      const Solution dense = SolveDense(all);
      const auto If = ElectrodeCurrents(step.combined(), fast, kGamma);
      const auto Id = ElectrodeCurrents(all, dense, kGamma);
      for (int i = 0; i < 2; ++i) EXPECT_NEAR(If[i], Id[i], 1e-10 * std::abs(Id[i])) << tank << k;
      EXPECT_LT((fast.phi - dense.phi).cwiseAbs().maxCoeff(), 1e-10 * 5.0) << tank << k;
      EXPECT_LT((fast.q - dense.q).cwiseAbs().maxCoeff(), 1e-10 * dense.q.cwiseAbs().maxCoeff());
      if (tank) {
        EXPECT_NEAR(fast.floating_potential[1], dense.floating_potential[1], 1e-10);
      }
    }
  }
}

}  // namespace
}  // namespace efish::bem3d
