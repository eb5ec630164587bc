#include "efish/validation/bem3d_convergence.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <tuple>

#include "efish/bem3d/compressed.h"
#include "efish/bem3d/meshes.h"
#include "efish/bem3d/solver.h"
#include "efish/core/error.h"
#include "efish/core/polyline.h"
#include "efish/electric/robot3d.h"

namespace efish::validation {

namespace {

using bem3d::Bc;
using bem3d::BoundaryKind;
using bem3d::ElementBc;

constexpr double kE0 = 1.0;     // applied field [V/m]
constexpr double kA = 0.05;     // sphere radius [m]
constexpr double kGamma = 1.0;  // water [S/m]

struct Errors {
  double phi = 0, q = 0, current = 0;
  int triangles = 0;
};

// The dense reference path, or the compressed solve (docs/bem3d.md "The compressed solve").
bem3d::Solution Solve(const bem3d::Mesh& mesh, const bem3d::SolveOptions& o, bool compressed) {
  return compressed ? bem3d::SolveCompressed(mesh, o) : bem3d::SolveDense(mesh, o);
}

struct Case3 {
  std::string name, description;
  std::function<Errors(int rings)> solve;
  bool potential = false, flux = false, current = false;
};

// A manufactured case: solved at a scale of its element sizes.
struct Manufactured3 {
  std::string name, description;
  std::function<Errors(double scale)> solve;
  bool hemisphere_robot = false;  ///< selected by include_hemisphere_robot, not _manufactured
};

// phi = sum_k q_k / (4 pi gamma |x - s_k|), point sources outside the water, and its gradient.
struct PointSources {
  std::vector<Vec3> at;
  std::vector<double> q;
  double Phi(const Vec3& x) const {
    double v = 0.0;
    for (std::size_t k = 0; k < at.size(); ++k) v += q[k] / (4 * kPi * kGamma * (x - at[k]).norm());
    return v;
  }
  Vec3 Grad(const Vec3& x) const {
    Vec3 g = Vec3::Zero();
    for (std::size_t k = 0; k < at.size(); ++k) {
      const Vec3 d = x - at[k];
      g -= q[k] * d / (4 * kPi * kGamma * std::pow(d.norm(), 3));
    }
    return g;
  }
  /// dphi/dn integrated over a triangle: its 4^levels similar sub-triangles, each by the
  /// 3-point edge-midpoint rule (exact for quadratics).
  double Flux(const std::array<Vec3, 3>& p, const Vec3& n, int levels = 4) const {
    if (levels == 0) {
      const double area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
      double sum = 0.0;
      for (int k = 0; k < 3; ++k) sum += Grad(0.5 * (p[k] + p[(k + 1) % 3])).dot(n);
      return area * sum / 3.0;
    }
    const Vec3 a = 0.5 * (p[0] + p[1]), b = 0.5 * (p[1] + p[2]), c = 0.5 * (p[2] + p[0]);
    return Flux({p[0], a, c}, n, levels - 1) + Flux({a, p[1], b}, n, levels - 1) +
           Flux({c, b, p[2]}, n, levels - 1) + Flux({a, b, c}, n, levels - 1);
  }
};

// Solves a mesh whose triangles are Dirichlet (electrodes, id >= 0) or Neumann with the exact
// data, and compares: the electrodes' currents with the exact fluxes through their triangles
// (relative to the largest), the potential where it is unknown (relative to its largest).
Errors ManufacturedErrors(bem3d::Mesh& mesh, const PointSources& src, bool compressed) {
  for (int t = 0; t < mesh.size(); ++t) {
    const bem3d::Facet f = mesh.FacetOf(t);
    bem3d::ElementBc& bc = mesh.triangles[t].bc;
    bc.value = bc.type == Bc::kDirichlet ? src.Phi(f.centroid) : src.Grad(f.centroid).dot(f.normal);
  }
  bem3d::ValidateMesh(mesh);
  const bem3d::Solution sol = Solve(mesh, {}, compressed);
  const std::vector<double> I = bem3d::ElectrodeCurrents(mesh, sol, kGamma);
  std::vector<double> exact(I.size(), 0.0);
  double phi_scale = 0.0, phi_error = 0.0;
  for (int t = 0; t < mesh.size(); ++t) {
    const bem3d::Facet f = mesh.FacetOf(t);
    const bem3d::ElementBc& bc = mesh.triangles[t].bc;
    if (bc.type == Bc::kDirichlet) {
      exact[bc.electrode] -= kGamma * src.Flux(f.p, f.normal);
    } else {
      const double e = src.Phi(f.centroid);
      phi_scale = std::max(phi_scale, std::abs(e));
      phi_error = std::max(phi_error, std::abs(sol.phi(t) - e));
    }
  }
  Errors out;
  double largest = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < I.size(); ++i) {
    largest = std::max(largest, std::abs(exact[i]));
    worst = std::max(worst, std::abs(I[i] - exact[i]));
  }
  out.current = worst / largest;
  out.phi = phi_error / phi_scale;
  out.triangles = mesh.size();
  return out;
}

std::vector<Manufactured3> ManufacturedCases(bool compressed) {
  std::vector<Manufactured3> cases;
  // The robot in a close box: 30 mm patches (each cut into 2, 3 and 4 pieces) or the paper's
  // 15 mm hemispheres.
  auto robot_in_tank = [compressed](double scale, bool hemispheres) {
    model::RobotGeometry g;
    electric::Meshing3 m;
    m.robot_element_m = 0.015 * scale;
    if (hemispheres) {
      m.electrode_element_m = 0.0075 * scale;
    } else {
      for (model::ElectrodeSpec& e : g.electrodes) e.size_m = 0.03;
      g.Validate();
      m.electrodes = electric::ElectrodeShape3::kPatch;
    }
    const Pose2 nose{Vec2(0.2, 0.0), 0.0};
    const std::array<double, 2> q = {0.15, -0.1};
    const double axis = 0.06;
    bem3d::Mesh mesh;
    bem3d::BoxSurface box;
    box.lo = Vec3(-0.24, -0.08, 0.0);
    box.hi = Vec3(0.26, 0.08, 0.12);
    box.element_m = 0.03 * scale;
    box.bc = [](const Vec3&, const Vec3&) { return ElementBc{Bc::kNeumann, 0.0, -1}; };
    bem3d::AddBox(mesh, box);
    bem3d::Append(mesh, electric::BuildRobotMesh3(g, nose, q, axis, m));
    PointSources src;
    src.at = {Vec3(0.17, 0.0, axis), Vec3(0.0, 0.0, axis + 0.01), Vec3(0.5, 0.2, 0.2)};
    src.q = {2e-3, -1.5e-3, -5e-3};
    const TaggedPolygon outline = model::RobotOutline(g, nose, q);
    for (int k = 0; k < 2; ++k) {
      if (!PointInPolygon(src.at[k].head<2>(), outline.vertices))
        throw InternalError("manufactured_robot_in_tank: a source is not inside the body");
    }
    return ManufacturedErrors(mesh, src, compressed);
  };
  cases.push_back(
      {"manufactured_robot_in_tank",
       "the 3-D AmphiBot (joints 0.15, -0.1 rad; 30 mm electrode patches, so that each is cut "
       "into 2, 3 and 4 pieces) in a close 0.5 x 0.16 x 0.12 m box tank: phi of a source in its "
       "head, one in its middle module and one outside the box; phi on the five electrodes, "
       "dphi/dn on the skin and the tank; robot elements 15 mm x scale, tank 30 mm x scale",
       [robot_in_tank](double scale) { return robot_in_tank(scale, false); }});
  cases.push_back(
      {"manufactured_hemisphere_robot_in_tank",
       "the same with the paper's hemispherical electrodes (15 mm diameter; electrode elements "
       "7.5 mm x scale)",
       [robot_in_tank](double scale) { return robot_in_tank(scale, true); }, true});
  cases.push_back(
      {"manufactured_column_in_tank",
       "an electrode column (r = 5 cm) from the floor to the free surface of a 0.5 x 0.35 x 0.2 "
       "m box: phi of a source on its axis inside it and one above the tank; phi on the column, "
       "dphi/dn on the tank; tank elements 40 mm x scale, column 20 mm x scale",
       [compressed](double scale) {
         bem3d::BoxSurface box;
         box.lo = Vec3(-0.2, -0.15, 0.0);
         box.hi = Vec3(0.3, 0.2, 0.2);
         box.element_m = 0.06 * scale;
         box.focus = Vec3(0.1, 0.05, 0.1);
         box.focus_element_m = 0.02 * scale;
         box.bc = [](const Vec3&, const Vec3&) { return ElementBc{Bc::kNeumann, 0.0, -1}; };
         bem3d::BoxSurface::Column col;
         col.center = Vec2(0.1, 0.05);
         col.radius = 0.05;
         col.element_m = 0.02 * scale;
         col.bc = ElementBc{Bc::kDirichlet, 0.0, 0};
         box.columns.push_back(col);
         bem3d::Mesh mesh;
         bem3d::AddBox(mesh, box);
         PointSources src;
         src.at = {Vec3(0.1, 0.05, 0.07), Vec3(0.1, 0.05, 0.32)};
         src.q = {2e-3, -5e-3};
         return ManufacturedErrors(mesh, src, compressed);
       }});
  return cases;
}

double Polar(const Vec3& x, const Vec3& c = Vec3::Zero()) {
  return std::acos(std::clamp((x - c).normalized().z(), -1.0, 1.0));
}

// A sphere of radius kA at the origin in the field -E0 z, with its equator as a ring.
bem3d::Mesh SphereInField(int rings, BoundaryKind kind, double ratio) {
  bem3d::Mesh mesh;
  bem3d::RingSurface s = bem3d::Sphere(Vec3::Zero(), kA, rings);
  s.rims = {kPi / 2};
  s.kind = kind;
  s.conductivity_ratio = ratio;
  bem3d::AddRingSurface(mesh, s);
  return mesh;
}

bem3d::SolveOptions UniformField() {
  bem3d::SolveOptions o;
  o.incident = [](const Vec3& x) { return -kE0 * x.z(); };
  return o;
}

// phi and q on a sphere in a uniform field: outside phi = -E0 cos t (r - K a^3 / r^2).
Errors SphereFieldErrors(int rings, BoundaryKind kind, double k, bool compressed) {
  const bem3d::Mesh mesh = SphereInField(rings, kind, k);
  const bem3d::Solution s = Solve(mesh, UniformField(), compressed);
  const double K = kind == BoundaryKind::kFloating ? 1.0
                   : kind == BoundaryKind::kMixed  ? -0.5
                                                   : (k - 1) / (k + 2);
  Errors e;
  double upper = 0.0;
  for (int m = 0; m < mesh.size(); ++m) {
    const bem3d::Facet f = mesh.FacetOf(m);
    const double t = Polar(f.centroid);
    const double phi = -kE0 * std::cos(t) * kA * (1 - K);
    const double q = kE0 * std::cos(t) * (1 + 2 * K);  // n into the sphere: -d/dr
    e.phi = std::max(e.phi, std::abs(s.phi(m) - phi) / (kE0 * kA));
    e.q = std::max(e.q, std::abs(s.q(m) - q) / kE0);
    if (f.centroid.z() > 0) upper -= kGamma * s.q(m) * f.area;
  }
  // Into the upper hemisphere: -gamma times the integral of (1 + 2 K) E0 cos t over it.
  e.current = std::abs(upper / (-(1 + 2 * K) * kPi * kA * kA * kGamma * kE0) - 1);
  return e;
}

std::vector<Case3> Cases(bool compressed) {
  std::vector<Case3> cases;
  cases.push_back({"sphere_electrode_unbounded",
                   "sphere electrode (a = 5 cm) at 1 V, unbounded water grounded at infinity: "
                   "I = 4 pi gamma a V",
                   [compressed](int rings) {
                     bem3d::Mesh mesh;
                     bem3d::RingSurface s = bem3d::Sphere(Vec3::Zero(), kA, rings);
                     s.bc = [](const Vec3&, double) { return ElementBc{Bc::kDirichlet, 1.0, 0}; };
                     bem3d::AddRingSurface(mesh, s);
                     bem3d::SolveOptions o;
                     o.infinity = bem3d::Infinity::kGrounded;
                     const bem3d::Solution sol = Solve(mesh, o, compressed);
                     const double I = -bem3d::ElectrodeCurrents(mesh, sol, kGamma)[0];
                     Errors e;
                     e.current = std::abs(I / (4 * kPi * kGamma * kA) - 1);
                     return e;
                   },
                   false, false, true});
  cases.push_back({"sphere_insulating_field",
                   "insulating sphere in a uniform field: surface phi = -(3/2) E0 a cos t",
                   [compressed](int rings) {
                     Errors e = SphereFieldErrors(rings, BoundaryKind::kMixed, 0.0, compressed);
                     e.q = e.current = 0;
                     return e;
                   },
                   true, false, false});
  cases.push_back({"sphere_conducting_field",
                   "perfectly conducting floating sphere in a uniform field: q = 3 E0 cos t, "
                   "each hemisphere carries 3 pi a^2 gamma E0",
                   [compressed](int rings) {
                     Errors e = SphereFieldErrors(rings, BoundaryKind::kFloating, 1.0, compressed);
                     e.phi = 0;
                     return e;
                   },
                   false, true, true});
  cases.push_back({"sphere_conductive_field",
                   "sphere of 4x the water's conductivity in a uniform field (transmission): "
                   "K = (k - 1)/(k + 2), each hemisphere carries (1 + 2K) pi a^2 gamma E0",
                   [compressed](int rings) {
                     return SphereFieldErrors(rings, BoundaryKind::kTransmission, 4.0, compressed);
                   },
                   true, true, true});
  cases.push_back(
      {"two_sphere_electrodes",
       "two sphere electrodes (a = 5 cm, centres 4a apart) at +-1 V, zero total "
       "current: the bispherical series",
       [compressed](int rings) {
         bem3d::Mesh mesh;
         for (int i = 0; i < 2; ++i) {
           bem3d::RingSurface s = bem3d::Sphere(Vec3((i ? 2.0 : -2.0) * kA, 0, 0), kA, rings);
           const double v = i ? -1.0 : 1.0;
           s.bc = [v, i](const Vec3&, double) { return ElementBc{Bc::kDirichlet, v, i}; };
           bem3d::AddRingSurface(mesh, s);
         }
         const bem3d::Solution sol = Solve(mesh, {}, compressed);
         const double I = bem3d::ElectrodeCurrents(mesh, sol, kGamma)[1];
         Errors e;
         e.current = std::abs(I / TwoSpheresCurrent(kA, 4 * kA, 1.0, kGamma) - 1);
         return e;
       },
       false, false, true});
  cases.push_back({"prolate_spheroid_insulating_field",
                   "insulating prolate spheroid (a = 10 cm along the field, b = 5 cm): "
                   "surface phi = -E0 z / (1 - L)",
                   [compressed](int rings) {
                     const double a = 2 * kA, b = kA;
                     bem3d::Mesh mesh;
                     bem3d::AddRingSurface(mesh, bem3d::Spheroid(Vec3::Zero(), a, b, rings));
                     const bem3d::Solution sol = Solve(mesh, UniformField(), compressed);
                     const double Ein = kE0 / (1 - ProlateDepolarisation(a, b));
                     Errors e;
                     for (int m = 0; m < mesh.size(); ++m) {
                       const Vec3 c = mesh.FacetOf(m).centroid;
                       // The exact surface point of the centroid's meridian parameter.
                       const double t = std::atan2(std::hypot(c.x(), c.y()) / b, c.z() / a);
                       e.phi = std::max(e.phi,
                                        std::abs(sol.phi(m) + Ein * a * std::cos(t)) / (kE0 * a));
                     }
                     return e;
                   },
                   true, false, false});
  return cases;
}

}  // namespace

double TwoSpheresCurrent(double a, double d, double V, double gamma) {
  const double beta = std::acosh(d * d / (2 * a * a) - 1);
  double s11 = 0.0, s12 = 0.0;
  for (int n = 0; n < 200; ++n) {
    s11 += 1.0 / (std::sinh(n * beta) + std::sinh((n + 1) * beta));
    if (n >= 1) s12 += 1.0 / std::sinh(n * beta);
  }
  // c11 and c12 over the permittivity (Smythe 5.08); Q1 = (c11 - c12) V.
  const double c11 = 4 * kPi * a * std::sinh(beta) * s11;
  const double c12 = -4 * kPi * (a * a / d) * std::sinh(beta) * s12;
  return gamma * (c11 - c12) * V;
}

double ProlateDepolarisation(double a, double b) {
  const double e = std::sqrt(1 - b * b / (a * a));
  return (1 - e * e) / (e * e) * (std::log((1 + e) / (1 - e)) / (2 * e) - 1);
}

std::vector<CaseStudy> RunBem3dConvergence(const Bem3dConvergenceOptions& options) {
  std::vector<CaseStudy> out;
  std::vector<bool> solvers = {false};
  if (options.include_compressed) solvers.push_back(true);
  // Each case on the dense path, then (named *_compressed) on the compressed solve.
  const auto named = [](const std::string& name, const std::string& description, bool c) {
    return std::pair{
        c ? name + "_compressed" : name,
        c ? description + "; the compressed solve (hierarchical matrices, GMRES)" : description};
  };
  for (const bool compressed : solvers) {
    for (const Case3& c : options.include_analytic ? Cases(compressed) : std::vector<Case3>{}) {
      CaseStudy s;
      std::tie(s.name, s.description) = named(c.name, c.description, compressed);
      s.element = ElementType::kConstant;
      s.expected_order = 2.0;
      std::vector<double> h;
      for (int rings : options.rings) {
        const Errors e = c.solve(rings);
        s.n.push_back(rings);
        h.push_back(1.0 / rings);
        if (c.potential) s.error_potential.push_back(e.phi);
        if (c.flux) s.error_flux.push_back(e.q);
        if (c.current) s.error_current.push_back(e.current);
      }
      // The order is fitted on the case's current (a capacitance-type quantity) or, without one,
      // its potential; the pointwise errors are reported beside it (docs/bem3d.md).
      FinishStudy(
          s, h,
          c.current ? std::vector<std::string>{"current"} : std::vector<std::string>{"potential"});
      out.push_back(std::move(s));
    }
    for (const Manufactured3& c : ManufacturedCases(compressed)) {
      if (c.hemisphere_robot ? !options.include_hemisphere_robot : !options.include_manufactured)
        continue;
      if (compressed && c.hemisphere_robot) continue;  // the dense path's long case only
      CaseStudy s;
      std::tie(s.name, s.description) = named(c.name, c.description, compressed);
      s.element = ElementType::kConstant;
      // First order: on a polyhedral surface with edges (the robot's caps, the column's foot)
      // and triangles cut from a grid, centroid collocation loses the superconvergence that gives
      // the spheres' currents their second order, and the guaranteed order of constant elements
      // is 1 (docs/bem3d.md). What the cases reach beyond it is reported, not assumed.
      s.expected_order = 1.0;
      std::vector<double> h;
      for (double scale : options.scales) {
        const Errors e = c.solve(scale);
        s.n.push_back(e.triangles);
        h.push_back(scale);
        s.error_potential.push_back(e.phi);
        s.error_current.push_back(e.current);
      }
      FinishStudy(s, h, {"current"});
      out.push_back(std::move(s));
    }
  }
  return out;
}

}  // namespace efish::validation
