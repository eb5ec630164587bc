#include "efish/hydro/fluid.h"

#include <cmath>

#include "efish/core/error.h"

namespace efish::hydro {

using dynamics::Mat6;
using dynamics::Vec6;

double LaminarSkinFriction(double speed_m_s, double length_m, double viscosity_m2_s) {
  return 1.328 / std::sqrt(speed_m_s * length_m / viscosity_m2_s);
}

Fluid::Fluid(Geometry geometry, Options options)
    : geometry_(std::move(geometry)), options_(options) {
  if (!(options_.density > 0) || options_.skin_friction < 0 || options_.cross_flow < 0 ||
      options_.nose_drag < 0) {
    throw InputError("hydrodynamics: density must be positive and drag coefficients >= 0");
  }
  const auto positive = [](double c) { return c > 0 && std::isfinite(c); };
  for (const LinkSlices& l : geometry_.links)
    for (const Slice& sl : l.slices)
      if (!positive(sl.lateral_coefficient))
        throw InternalError("hydrodynamics: a slice's added-mass coefficient must be positive");
  if (!positive(geometry_.tail_coefficient))
    throw InternalError("hydrodynamics: the tail's added-mass coefficient must be positive");
}

double Fluid::LateralAddedMass(double half_height, double coefficient) const {
  const double c = options_.section_added_mass ? coefficient : 1.0;
  return c * options_.density * kPi * half_height * half_height;
}

double Fluid::TailAddedMass() const {
  return LateralAddedMass(geometry_.tail_half_height, geometry_.tail_coefficient);
}

Mat6 Fluid::AddedInertia(const LinkSlices& link) const {
  Mat6 I = Mat6::Zero();
  for (const Slice& s : link.slices) {
    // A slice at r = (x, 0, 0) with translational added mass M = diag(0, m_n, m_b) ds:
    // [r x M r x^T, r x M; M r x^T, M].
    Mat3 M = Mat3::Zero();
    M(1, 1) = LateralAddedMass(s.half_height, s.lateral_coefficient) * s.length;
    M(2, 2) = options_.density * kPi * s.half_width * s.half_width * s.length;
    const Mat3 rx = dynamics::Skew(Vec3(s.x, 0, 0));
    I.topLeftCorner<3, 3>() += rx * M * rx.transpose();
    I.topRightCorner<3, 3>() += rx * M;
    I.bottomLeftCorner<3, 3>() += M * rx.transpose();
    I.bottomRightCorner<3, 3>() += M;
  }
  return I;
}

void Fluid::FoldAddedMass(dynamics::Model& model) const {
  for (auto& b : model.bodies) b.added.setZero();
  if (!options_.added_mass) return;
  for (const auto& link : geometry_.links) {
    if (link.body < 0 || link.body >= static_cast<int>(model.bodies.size())) {
      throw InternalError("hydro: slices on a body the model does not have");
    }
    model.bodies[link.body].added += AddedInertia(link);
  }
}

namespace {
// Wrench (about the body origin) of a force F applied at r (body coordinates).
inline Vec6 WrenchAt(const Vec3& r, const Vec3& F) {
  Vec6 w;
  w.head<3>() = r.cross(F);
  w.tail<3>() = F;
  return w;
}
// Velocity of the body point r.
inline Vec3 PointVelocity(const Vec6& v, const Vec3& r) {
  return v.tail<3>() + v.head<3>().cross(r);
}
}  // namespace

void Fluid::AddWrenches(const dynamics::Data& data, dynamics::Wrenches& out) const {
  const double rho = options_.density;
  if (options_.resistive) {
    for (const auto& link : geometry_.links) {
      const Vec6& v = data.v[link.body];
      for (const Slice& s : link.slices) {
        const Vec3 r(s.x, 0, 0);
        const Vec3 V = PointVelocity(v, r);
        const double u = V.x(), w = V.y();
        const Vec3 F(
            -0.5 * rho * options_.skin_friction * s.perimeter * std::abs(u) * u * s.length,
            -0.5 * rho * options_.cross_flow * 2 * s.half_height * std::abs(w) * w * s.length, 0.0);
        out[link.body] += WrenchAt(r, F);
      }
    }
    const Vec3 r(geometry_.nose_x, 0, 0);
    const double u = PointVelocity(data.v[geometry_.nose_body], r).x();
    out[geometry_.nose_body] += WrenchAt(
        r, Vec3(-0.5 * rho * options_.nose_drag * geometry_.frontal_area * std::abs(u) * u, 0, 0));
  }
  if (options_.tail_term) {
    const Vec3 r(geometry_.tail_x, 0, 0);
    const Vec3 V = PointVelocity(data.v[geometry_.tail_body], r);
    const double u = V.x(), w = V.y();
    const double m = TailAddedMass();
    out[geometry_.tail_body] += WrenchAt(r, Vec3(0.5 * m * w * w, -m * u * w, 0.0));
  }
}

double Fluid::Power(const dynamics::Data& data) const {
  dynamics::Wrenches w(data.v.size(), Vec6::Zero());
  AddWrenches(data, w);
  double p = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) p += w[i].dot(data.v[i]);
  return p;
}

}  // namespace efish::hydro
