#include "efish/model/amphibot.h"

#include <algorithm>

#include "efish/bem/added_mass.h"
#include "efish/core/error.h"

namespace efish::model {

namespace {
// Spatial inertia (in a frame whose origin is the joint at arclength s_joint, x forward) of the
// uniform box between arclengths s0 < s1 behind the nose, of width w and height h.
dynamics::Mat6 Segment(double s0, double s1, double s_joint, double w, double h, double density) {
  const double len = s1 - s0;
  const double m = density * len * w * h;
  const Vec3 com(s_joint - 0.5 * (s0 + s1), 0.0, 0.0);
  return dynamics::SpatialInertia(m, com, dynamics::BoxInertia(m, Vec3(len, w, h)));
}
}  // namespace

MassSegments MassSegmentsOf(const RobotGeometry& g) {
  // joint - 0.02 m, written as the AmphiBot's segment ends (0.130, 0.220) moved with their joints,
  // so that the default robot gets exactly those (0.15 - 0.02 is 0.12999999999999998 in doubles,
  // and a closed-loop run would not stay bit-identical to the results measured with them).
  const RobotGeometry amphibot;
  const MassSegments seg{0.130 + (g.joint1_m - amphibot.joint1_m),
                         0.220 + (g.joint2_m - amphibot.joint2_m)};
  if (!(seg.head_end_m > 0.0)) {
    throw InputError(
        "robot geometry: joint1_m must exceed the modules' 0.02 m overhang ahead of "
        "their joint axes");
  }
  return seg;
}

dynamics::Model AmphiBotChain(const RobotGeometry& g, double rho) {
  g.Validate();
  const MassSegments seg = MassSegmentsOf(g);
  dynamics::Model model;
  dynamics::Body head;
  head.name = "head";
  head.inertia = Segment(0.0, seg.head_end_m, 0.0, g.width_m, g.height_m, rho);
  model.bodies.push_back(head);

  dynamics::Body m2;
  m2.name = "m2";
  m2.parent = 0;
  m2.tree = dynamics::Transform{Mat3::Identity(), Vec3(-g.joint1_m, 0, 0)};
  m2.inertia = Segment(seg.head_end_m, seg.m2_end_m, g.joint1_m, g.width_m, g.height_m, rho);
  model.bodies.push_back(m2);

  dynamics::Body m3;
  m3.name = "m3+fin";
  m3.parent = 1;
  m3.tree = dynamics::Transform{Mat3::Identity(), Vec3(-(g.joint2_m - g.joint1_m), 0, 0)};
  m3.inertia = Segment(seg.m2_end_m, g.fin_start_m, g.joint2_m, g.width_m, g.height_m, rho) +
               Segment(g.fin_start_m, g.length_m, g.joint2_m, g.fin_thickness_m, g.height_m, rho);
  model.bodies.push_back(m3);
  model.Validate();
  return model;
}

namespace {
double SectionCoefficient(double width, double height, double edge_radius) {
  // C_A = m_a / (rho pi (height / 2)^2) of the rounded rectangle moving across its width
  // (docs/hydro.md "Section added mass"); 1 mm elements: within 1e-4 of the converged value.
  const double r = std::min(edge_radius, 0.45 * std::min(width, height));
  bem::AddedMassOptions o;
  o.element_size = std::min(1e-3, 0.1 * std::min(width, height));
  const double b = 0.5 * height, rho = 1000.0;
  return bem::SectionAddedMass(bem::RoundedRectangle(width, height, r, 16), Vec2(1, 0), rho, o) /
         (rho * kPi * b * b);
}
}  // namespace

hydro::Geometry AmphiBotHydro(const RobotGeometry& g, int n) {
  const MassSegments seg = MassSegmentsOf(g);
  hydro::Geometry h;
  const double module_ca = SectionCoefficient(g.width_m, g.height_m, g.edge_radius_m);
  const double fin_ca = SectionCoefficient(g.fin_thickness_m, g.height_m, g.edge_radius_m);
  auto add = [&](int body, double s0, double s1, double s_joint, double width, double ca) {
    hydro::LinkSlices* link = nullptr;
    for (auto& l : h.links) {
      if (l.body == body) link = &l;
    }
    if (!link) {
      h.links.push_back({body, {}});
      link = &h.links.back();
    }
    const double ds = (s1 - s0) / n;
    for (int k = 0; k < n; ++k) {
      const double s = s0 + (k + 0.5) * ds;
      link->slices.push_back(
          {s_joint - s, ds, 0.5 * width, 0.5 * g.height_m, 2 * (width + g.height_m), ca});
    }
  };
  add(0, 0.0, seg.head_end_m, 0.0, g.width_m, module_ca);
  add(1, seg.head_end_m, seg.m2_end_m, g.joint1_m, g.width_m, module_ca);
  add(2, seg.m2_end_m, g.fin_start_m, g.joint2_m, g.width_m, module_ca);
  add(2, g.fin_start_m, g.length_m, g.joint2_m, g.fin_thickness_m, fin_ca);
  h.tail_body = 2;
  h.tail_x = g.joint2_m - g.length_m;
  h.tail_half_height = 0.5 * g.height_m;
  h.tail_coefficient = fin_ca;
  h.nose_body = 0;
  h.nose_x = 0.0;
  h.frontal_area = g.width_m * g.height_m;
  return h;
}

}  // namespace efish::model
