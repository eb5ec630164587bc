// Fluid forces on a chain of rigid links (docs/physics.md section 4; Boyer et al. 2008, Porez et
// al. 2014): Lighthill's large-amplitude elongated-body theory (reactive) + Taylor-like drag
// (resistive). Each link carries slices (planar cross-sections) along its body x axis (the
// backbone, t = +x toward the nose, n = +y lateral, b = +z vertical).
//
// Reactive part. Each slice has the lateral added mass m_n = C_A rho pi b_z^2 of its section (C_A
// from the section's own potential flow, bem::SectionAddedMass; 1 for an ellipse or a plate, and
// with Options::section_added_mass off), m_b = rho pi b_y^2 vertically, none along t. They are
// integrated into a 6x6 added inertia per link and folded into the link's inertia (implicit
// added mass; FoldAddedMass). The chain dynamics then produce -(I_a a + v x* I_a v) on each link:
// the -d/dt integral of the slices' momentum (Kirchhoff). What remains explicit is Lighthill's
// terminal term at the trailing edge, F = -m_n u w n + 1/2 m_n w^2 t (u = V.t, w = V.n).
//
// Resistive part, per unit length, opposite to the slice's velocity:
//   f = -1/2 rho [C_f P |u| u t + C_n (2 b_z) |w| w n],  nose: -1/2 rho C_x S_front |u| u t.
#pragma once

#include "efish/core/rules.h"

#include <vector>

#include "efish/dynamics/chain.h"

namespace efish::hydro {

/// Water's kinematic viscosity near 20 C [m^2/s].
inline constexpr double kWaterKinematicViscosity_m2_s = 1e-6;

/// The laminar flat plate's mean skin-friction coefficient (Blasius) 1.328 / sqrt(Re) at
/// Re = U L / nu for a body of length L swimming at U.
double LaminarSkinFriction(double speed_m_s, double length_m,
                           double viscosity_m2_s = kWaterKinematicViscosity_m2_s);

struct Slice {
  double x;            ///< position along the link's body x axis [m]
  double length;       ///< backbone length it stands for [m]
  double half_width;   ///< b_y [m]
  double half_height;  ///< b_z [m]
  double perimeter;    ///< wetted perimeter [m]
  /// C_A of the section's lateral added mass, m_n = C_A rho pi b_z^2 (docs/hydro.md "Section
  /// added mass"); 1 = an ellipse's or a flat plate's.
  double lateral_coefficient = 1.0;
};

struct LinkSlices {
  int body = 0;
  std::vector<Slice> slices;
};

struct Geometry {
  std::vector<LinkSlices> links;
  int tail_body = 0;              ///< body carrying the trailing edge
  double tail_x = 0.0;            ///< trailing edge on that body's x axis [m]
  double tail_half_height = 0;    ///< fin half-span for m_n at the tail [m]
  double tail_coefficient = 1.0;  ///< C_A of the fin's section at the tail
  int nose_body = 0;
  double nose_x = 0.0;        ///< nose tip on the head's x axis [m]
  double frontal_area = 0.0;  ///< S_front [m^2]
};

/// Which terms act, and the coefficients (documented defaults; a scenario can override them).
struct Options {
  double density = 1000.0;  ///< rho [kg/m^3]
  bool added_mass = true;   ///< reactive: implicit added inertia
  bool tail_term = true;    ///< reactive: Lighthill's terminal term
  bool resistive = true;    ///< resistive drag
  /// Skin friction: LaminarSkinFriction at the swimming speed's fixed point (docs/hydro.md): the
  /// paper's gait at this C_f swims U = 0.1826 m/s, L = 0.39 m, Re = 71200, 1.328 / sqrt(Re) =
  /// 0.00498 (`efish validate hydro` checks the two agree).
  double skin_friction = 0.00498;
  double cross_flow = 1.8;  ///< C_n: flat-faced box in cross flow (1.5-2)
  double nose_drag = 0.5;   ///< C_x: blunt nose
  /// The slices' own section coefficients C_A (Slice::lateral_coefficient); off: C_A = 1, the
  /// ellipse's rho pi b_z^2 for every section.
  bool section_added_mass = true;

  /// The scenario keys (`hydro.*`, docs/scenario.md); the density is the water's.
  template <class V>
  void Visit(V& v) {
    v("skin_friction", skin_friction, schema::NonNegative());
    v("cross_flow", cross_flow, schema::NonNegative());
    v("nose_drag", nose_drag, schema::NonNegative());
    v("added_mass", added_mass);
    v("tail_term", tail_term);
    v("resistive", resistive);
    v("section_added_mass", section_added_mass);
  }
};

class Fluid {
 public:
  Fluid(Geometry geometry, Options options);

  /// The 6x6 added inertia of `link` (body coordinates) from its slices.
  dynamics::Mat6 AddedInertia(const LinkSlices& link) const;

  /// Sets each body's `added` inertia (zero when options.added_mass is off).
  void FoldAddedMass(dynamics::Model& model) const;

  /// Adds the explicit fluid wrenches (tail term, resistive) for the body velocities in
  /// data.v (call dynamics::Kinematics first) to `out` (body coordinates).
  void AddWrenches(const dynamics::Data& data, dynamics::Wrenches& out) const;

  /// Power the explicit fluid wrenches deliver to the bodies [W] (negative: dissipated).
  double Power(const dynamics::Data& data) const;

  const Geometry& geometry() const { return geometry_; }
  const Options& options() const { return options_; }

  /// Lateral added mass per unit length of a section of half-height b_z [kg/m], C_A rho pi b_z^2
  /// (C_A = `coefficient` when options.section_added_mass, else 1).
  double LateralAddedMass(double half_height, double coefficient = 1.0) const;
  /// The tail's m_n: the fin's section at the trailing edge.
  double TailAddedMass() const;

 private:
  Geometry geometry_;
  Options options_;
};

}  // namespace efish::hydro
