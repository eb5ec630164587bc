#include "efish/bem/kernels.h"
#include "efish/core/polyline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

namespace efish::bem {
namespace {

// Adaptive Simpson quadrature, the slow and obviously correct reference.
double Adaptive(const std::function<double(double)>& f, double a, double b, double tol,
                int depth = 0) {
  const double m = 0.5 * (a + b);
  const double fa = f(a), fm = f(m), fb = f(b);
  const double whole = (b - a) / 6 * (fa + 4 * fm + fb);
  const double lm = 0.5 * (a + m), rm = 0.5 * (m + b);
  const double left = (m - a) / 6 * (fa + 4 * f(lm) + fm);
  const double right = (b - m) / 6 * (fm + 4 * f(rm) + fb);
  if (depth > 40 || std::abs(left + right - whole) < 15 * tol) {
    return left + right + (left + right - whole) / 15;
  }
  return Adaptive(f, a, m, tol / 2, depth + 1) + Adaptive(f, m, b, tol / 2, depth + 1);
}

struct Quad {
  double single, dbl;
};
Quad Reference(const Vec2& x, const Vec2& a, const Vec2& b, double log_scale) {
  const double len = (b - a).norm();
  const Vec2 t = (b - a) / len, n(t.y(), -t.x());
  auto g = [&](double s) {
    const Vec2 r = a + s * t - x;
    return (log_scale - std::log(r.norm())) / (2 * kPi);
  };
  auto h = [&](double s) {
    const Vec2 r = a + s * t - x;
    return -r.dot(n) / r.squaredNorm() / (2 * kPi);
  };
  return {Adaptive(g, 0, len, 1e-14), Adaptive(h, 0, len, 1e-14)};
}

TEST(Kernels, MatchAdaptiveQuadratureOffTheElement) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec2 a(u(rng), u(rng)), b(u(rng), u(rng));
    Vec2 x(u(rng), u(rng));
    if ((b - a).norm() < 0.1) continue;
    // Keep x at least 1 % of the length away so that the reference converges.
    if (DistanceToSegment(x, a, b) < 0.01 * (b - a).norm()) continue;
    const double ls = 0.3 * u(rng);
    const Layers k = StraightLayers(x, a, b, ls, false);
    const Quad r = Reference(x, a, b, ls);
    EXPECT_NEAR(k.single, r.single, 1e-11) << trial;
    EXPECT_NEAR(k.dbl, r.dbl, 1e-10) << trial;
  }
}

TEST(Kernels, SelfTermIsTheClosedForm) {
  const Vec2 a(0.3, -0.2), b(0.9, 0.6);
  const double L = (b - a).norm();
  const Layers k = StraightLayers(0.5 * (a + b), a, b, 0.0, true);
  EXPECT_NEAR(k.single, L / (2 * kPi) * (1 - std::log(L / 2)), 1e-15);
  EXPECT_EQ(k.dbl, 0.0);
  // Collinear point beyond the end: H = 0, G by the primitive with eta = 0.
  const Layers c = StraightLayers(b + 0.5 * (b - a), a, b, 0.0, false);
  EXPECT_NEAR(c.dbl, 0.0, 1e-15);
  const Quad r = Reference(b + 0.5 * (b - a), a, b, 0.0);
  EXPECT_NEAR(c.single, r.single, 1e-12);
}

TEST(Kernels, ClosedPolygonAnglesSumToTheSolidAngle) {
  // Seen from inside a counter-clockwise polygon, sum H = -1; from outside, 0.
  const std::vector<Vec2> v{{0, 0}, {2, 0}, {2, 1}, {1, 1.5}, {0, 1}};
  for (const Vec2& x : {Vec2(1.0, 0.5), Vec2(3.0, 3.0)}) {
    double sum = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      sum += StraightLayers(x, v[i], v[(i + 1) % v.size()], 0.0, false).dbl;
    }
    EXPECT_NEAR(sum, x.x() < 2 ? -1.0 : 0.0, 1e-14);
  }
}

TEST(Kernels, GradientsMatchFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec2 a(u(rng), u(rng)), b(u(rng), u(rng)), x(u(rng), u(rng));
    if ((b - a).norm() < 0.1 || DistanceToSegment(x, a, b) < 0.05) continue;
    const LayerGradients g = StraightLayerGradients(x, a, b);
    const double h = 1e-6;
    for (int d = 0; d < 2; ++d) {
      Vec2 e = Vec2::Zero();
      e[d] = h;
      const Layers p = StraightLayers(x + e, a, b, 0.0, false);
      const Layers m = StraightLayers(x - e, a, b, 0.0, false);
      EXPECT_NEAR(g.single[d], (p.single - m.single) / (2 * h), 1e-7) << trial;
      EXPECT_NEAR(g.dbl[d], (p.dbl - m.dbl) / (2 * h), 1e-6) << trial;
    }
  }
}

}  // namespace
}  // namespace efish::bem
