#include "efish/bem3d/kernels.h"

#include <cmath>
#include <vector>

namespace efish::bem3d {

namespace {
constexpr double kInv4Pi = 0.25 / kPi;

// Gauss-Legendre nodes and weights on [0, 1] (Newton on the Legendre polynomial).
void GaussLegendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(n, 0.0);
  w.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      const double pn = n == 0 ? 1.0 : (n == 1 ? z : p1);
      const double pn1 = n == 1 ? 1.0 : p0;
      dp = n * (z * pn - pn1) / (z * z - 1);
      const double dz = pn / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[i] = 0.5 * (1 - z);
    w[i] = 1.0 / ((1 - z * z) * dp * dp);  // 2 / ((1 - z^2) P'^2), halved for [0, 1]
  }
}

void Quadrature(const Vec3& x, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n,
                const std::vector<double>& gx, const std::vector<double>& gw, int levels,
                Layers& out) {
  if (levels > 0) {
    const Vec3 ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
    Quadrature(x, a, ab, ca, n, gx, gw, levels - 1, out);
    Quadrature(x, ab, b, bc, n, gx, gw, levels - 1, out);
    Quadrature(x, ca, bc, c, n, gx, gw, levels - 1, out);
    Quadrature(x, ab, bc, ca, n, gx, gw, levels - 1, out);
    return;
  }
  // y(u, v) = a + u (b - a) + u v (c - b), Jacobian 2 A u.
  const double area2 = (b - a).cross(c - a).norm();
  for (std::size_t i = 0; i < gx.size(); ++i) {
    for (std::size_t j = 0; j < gx.size(); ++j) {
      const double u = gx[i], v = gx[j];
      const Vec3 y = a + u * (b - a) + u * v * (c - b);
      const Vec3 r = x - y;
      const double R = r.norm();
      const double wt = gw[i] * gw[j] * area2 * u;
      out.single += wt * kInv4Pi / R;
      out.dbl += wt * kInv4Pi * r.dot(n) / (R * R * R);
    }
  }
}

// What both layers need of x and the triangle.
struct Seen {
  Vec3 n;
  std::array<Vec3, 3> R;
  std::array<double, 3> r;
  double d = 0.0;  // signed height of x above the plane, along n
  double omega = 0.0;
};

Seen SeenFrom(const Vec3& x, const std::array<Vec3, 3>& p) {
  Seen g;
  const Vec3 N = (p[1] - p[0]).cross(p[2] - p[0]);
  const double area2 = N.norm();
  g.n = N / area2;
  for (int i = 0; i < 3; ++i) {
    g.R[i] = p[i] - x;
    g.r[i] = g.R[i].norm();
  }
  g.d = -g.R[0].dot(g.n);
  const double scale = std::sqrt(area2);
  const bool on_plane = std::abs(g.d) <= 1e-14 * scale;
  // The solid angle (van Oosterom and Strackee): its numerator is R0 . (R1 x R2) = -2 A d, so
  // Omega has the sign of -d, and the double layer, the integral of d / R^3 over 4 pi, is
  // -Omega / 4 pi. On the plane its principal value is zero.
  if (!on_plane) {
    const auto& R = g.R;
    const auto& r = g.r;
    const double num = R[0].dot(R[1].cross(R[2]));
    const double den =
        r[0] * r[1] * r[2] + R[0].dot(R[1]) * r[2] + R[0].dot(R[2]) * r[1] + R[1].dot(R[2]) * r[0];
    g.omega = 2.0 * std::atan2(num, den);
  }
  return g;
}

}  // namespace

double TriangleDoubleLayer(const Vec3& x, const std::array<Vec3, 3>& p) {
  return -kInv4Pi * SeenFrom(x, p).omega;
}

Layers TriangleLayers(const Vec3& x, const std::array<Vec3, 3>& p) {
  const Seen g = SeenFrom(x, p);
  const Vec3& n = g.n;
  const auto& R = g.R;
  const auto& r = g.r;
  const double d = g.d, omega = g.omega;
  // The single layer: sum over the edges of t0 times the integral of 1/R along the edge, minus
  // |d| times the solid angle's magnitude.
  double edges = 0.0;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const Vec3 e = p[j] - p[i];
    const double len = e.norm();
    const Vec3 s = e / len;
    const Vec3 m = s.cross(n);  // in-plane, out of the triangle
    const double t0 = R[i].dot(m);
    if (std::abs(t0) <= 1e-14 * len) continue;
    const double lm = R[i].dot(s), lp = R[j].dot(s);
    // log((r_j + l+) / (r_i + l-)), written with the larger of the two equivalent fractions'
    // terms to avoid cancellation ((r + l)(r - l) is the same at both ends).
    const double f =
        lp + lm >= 0 ? std::log((r[j] + lp) / (r[i] + lm)) : std::log((r[i] - lm) / (r[j] - lp));
    edges += t0 * f;
  }
  Layers out;
  out.single = kInv4Pi * (edges - std::abs(d) * std::abs(omega));
  out.dbl = -kInv4Pi * omega;
  return out;
}

Layers TriangleLayersByQuadrature(const Vec3& x, const std::array<Vec3, 3>& p, int n, int levels) {
  std::vector<double> gx, gw;
  GaussLegendre(n, gx, gw);
  const Vec3 N = (p[1] - p[0]).cross(p[2] - p[0]);
  Layers out;
  Quadrature(x, p[0], p[1], p[2], N / N.norm(), gx, gw, levels, out);
  return out;
}

}  // namespace efish::bem3d
