// The 3-D solver on spheres: meshes that are closed and face the right way, the boundary kinds,
// independence of the length unit. (The observed orders are in tests/validation.)
#include "efish/bem3d/solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "efish/bem3d/meshes.h"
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
  SolveOptions3 o;
  o.infinity = Infinity::kGrounded;
  const Solution3 s = SolveDense(mesh, o);
  const double I = ElectrodeCurrents(mesh, s, kGamma)[0];
  // Out of the electrode at +2 V: the current into it is negative; I = 4 pi gamma a V.
  EXPECT_NEAR(-I / (4 * kPi * kGamma * a * V), 1.0, 0.01);
  // With zero total current instead, a lone electrode carries none and sits at infinity's
  // potential.
  const Solution3 z = SolveDense(mesh);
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
  SolveOptions3 o;
  o.incident = [](const Vec3& x) { return -x.z(); };  // E0 = 1 V/m along +z
  const Solution3 sol = SolveDense(mesh, o);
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

}  // namespace
}  // namespace efish::bem3d
