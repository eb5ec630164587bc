#include "efish/validation/bem3d_convergence.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "efish/bem3d/meshes.h"
#include "efish/bem3d/solver.h"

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
};

struct Case3 {
  std::string name, description;
  std::function<Errors(int rings)> solve;
  bool potential = false, flux = false, current = false;
};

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

bem3d::SolveOptions3 UniformField() {
  bem3d::SolveOptions3 o;
  o.incident = [](const Vec3& x) { return -kE0 * x.z(); };
  return o;
}

// phi and q on a sphere in a uniform field: outside phi = -E0 cos t (r - K a^3 / r^2).
Errors SphereFieldErrors(int rings, BoundaryKind kind, double k) {
  const bem3d::Mesh mesh = SphereInField(rings, kind, k);
  const bem3d::Solution3 s = bem3d::SolveDense(mesh, UniformField());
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

std::vector<Case3> Cases() {
  std::vector<Case3> cases;
  cases.push_back({"sphere_electrode_unbounded",
                   "sphere electrode (a = 5 cm) at 1 V, unbounded water grounded at infinity: "
                   "I = 4 pi gamma a V",
                   [](int rings) {
                     bem3d::Mesh mesh;
                     bem3d::RingSurface s = bem3d::Sphere(Vec3::Zero(), kA, rings);
                     s.bc = [](const Vec3&, double) { return ElementBc{Bc::kDirichlet, 1.0, 0}; };
                     bem3d::AddRingSurface(mesh, s);
                     bem3d::SolveOptions3 o;
                     o.infinity = bem3d::Infinity::kGrounded;
                     const bem3d::Solution3 sol = bem3d::SolveDense(mesh, o);
                     const double I = -bem3d::ElectrodeCurrents(mesh, sol, kGamma)[0];
                     Errors e;
                     e.current = std::abs(I / (4 * kPi * kGamma * kA) - 1);
                     return e;
                   },
                   false, false, true});
  cases.push_back({"sphere_insulating_field",
                   "insulating sphere in a uniform field: surface phi = -(3/2) E0 a cos t",
                   [](int rings) {
                     Errors e = SphereFieldErrors(rings, BoundaryKind::kMixed, 0.0);
                     e.q = e.current = 0;
                     return e;
                   },
                   true, false, false});
  cases.push_back({"sphere_conducting_field",
                   "perfectly conducting floating sphere in a uniform field: q = 3 E0 cos t, "
                   "each hemisphere carries 3 pi a^2 gamma E0",
                   [](int rings) {
                     Errors e = SphereFieldErrors(rings, BoundaryKind::kFloating, 1.0);
                     e.phi = 0;
                     return e;
                   },
                   false, true, true});
  cases.push_back(
      {"sphere_conductive_field",
       "sphere of 4x the water's conductivity in a uniform field (transmission): "
       "K = (k - 1)/(k + 2), each hemisphere carries (1 + 2K) pi a^2 gamma E0",
       [](int rings) { return SphereFieldErrors(rings, BoundaryKind::kTransmission, 4.0); }, true,
       true, true});
  cases.push_back(
      {"two_sphere_electrodes",
       "two sphere electrodes (a = 5 cm, centres 4a apart) at +-1 V, zero total "
       "current: the bispherical series",
       [](int rings) {
         bem3d::Mesh mesh;
         for (int i = 0; i < 2; ++i) {
           bem3d::RingSurface s = bem3d::Sphere(Vec3((i ? 2.0 : -2.0) * kA, 0, 0), kA, rings);
           const double v = i ? -1.0 : 1.0;
           s.bc = [v, i](const Vec3&, double) { return ElementBc{Bc::kDirichlet, v, i}; };
           bem3d::AddRingSurface(mesh, s);
         }
         const bem3d::Solution3 sol = bem3d::SolveDense(mesh);
         const double I = bem3d::ElectrodeCurrents(mesh, sol, kGamma)[1];
         Errors e;
         e.current = std::abs(I / TwoSpheresCurrent(kA, 4 * kA, 1.0, kGamma) - 1);
         return e;
       },
       false, false, true});
  cases.push_back({"prolate_spheroid_insulating_field",
                   "insulating prolate spheroid (a = 10 cm along the field, b = 5 cm): "
                   "surface phi = -E0 z / (1 - L)",
                   [](int rings) {
                     const double a = 2 * kA, b = kA;
                     bem3d::Mesh mesh;
                     bem3d::AddRingSurface(mesh, bem3d::Spheroid(Vec3::Zero(), a, b, rings));
                     const bem3d::Solution3 sol = bem3d::SolveDense(mesh, UniformField());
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
  for (const Case3& c : Cases()) {
    CaseStudy s;
    s.name = c.name;
    s.description = c.description;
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
  return out;
}

}  // namespace efish::validation
