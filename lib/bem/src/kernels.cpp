#include "efish/bem/kernels.h"

#include <cmath>

namespace efish::bem {

namespace {
constexpr double kInv2Pi = 0.5 / kPi;

// Antiderivative of ln(rho / ell) d(xi), rho = sqrt(xi^2 + eta^2), eta >= 0.
inline double LogPrimitive(double xi, double eta, double log_scale) {
  const double rho2 = xi * xi + eta * eta;
  const double xlog = rho2 > 0.0 ? xi * (0.5 * std::log(rho2) - log_scale) : 0.0;
  return xlog - xi + eta * std::atan2(xi, eta);
}
}  // namespace

Layers StraightLayers(const Vec2& x, const Vec2& a, const Vec2& b, double log_scale, bool self) {
  const Vec2 d = b - a;
  const double len = d.norm();
  const Vec2 t = d / len;
  const Vec2 rel = x - a;
  const double u = rel.dot(t);
  const double eta = std::abs(Cross2(t, rel));
  Layers out;
  out.single =
      -kInv2Pi * (LogPrimitive(len - u, eta, log_scale) - LogPrimitive(-u, eta, log_scale));
  out.dbl = self ? 0.0 : -kInv2Pi * SubtendedAngle(x, a, b);
  return out;
}

LayerGradients StraightLayerGradients(const Vec2& x, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double len = d.norm();
  const Vec2 t = d / len;
  const Vec2 n(t.y(), -t.x());
  const Vec2 rel = x - a;
  const double u = rel.dot(t), v = rel.dot(n);
  const double ra2 = u * u + v * v;
  const double rb2 = (len - u) * (len - u) + v * v;
  const double theta = SubtendedAngle(x, a, b);
  // single layer S = -(1/2pi) int ln r ds; double layer D = (1/2pi) int v / r^2 ds.
  const double ds_du = kInv2Pi * 0.5 * std::log(rb2 / ra2);
  const double ds_dv = kInv2Pi * theta;
  const double dd_du = kInv2Pi * v * (1.0 / ra2 - 1.0 / rb2);
  const double dd_dv = -kInv2Pi * ((len - u) / rb2 + u / ra2);
  return {ds_du * t + ds_dv * n, dd_du * t + dd_dv * n};
}

}  // namespace efish::bem
