// The closed-form layer potentials of a flat triangle against quadrature, their own derivative
// and Gauss's theorem.
#include "efish/bem3d/kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace efish::bem3d {
namespace {

const std::array<Vec3, 3> kTri = {Vec3(0.1, -0.2, 0.3), Vec3(1.2, 0.1, 0.2), Vec3(0.4, 0.9, -0.1)};

Vec3 Normal(const std::array<Vec3, 3>& p) {
  return (p[1] - p[0]).cross(p[2] - p[0]).normalized();
}
Vec3 Centroid(const std::array<Vec3, 3>& p) {
  return (p[0] + p[1] + p[2]) / 3.0;
}

TEST(TriangleLayers, MatchQuadratureOffTheTriangle) {
  const Vec3 n = Normal(kTri), c = Centroid(kTri);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (const double height : {2.0, 0.5, 0.1, 0.02, -0.05, -0.3}) {
    for (int k = 0; k < 8; ++k) {
      // Over the triangle and beside it, at the given height above its plane.
      const Vec3 in_plane = c + 0.9 * Vec3(u(rng), u(rng), u(rng));
      const Vec3 x = in_plane - (in_plane - c).dot(n) * n + height * n;
      const Layers exact = TriangleLayers(x, kTri);
      const int levels = std::abs(height) < 0.1 ? 5 : 3;
      const Layers quad = TriangleLayersByQuadrature(x, kTri, 12, levels);
      EXPECT_NEAR(exact.single, quad.single, 1e-9 * std::abs(quad.single)) << height;
      EXPECT_NEAR(exact.dbl, quad.dbl, 1e-8 * std::abs(quad.dbl) + 1e-12) << height;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 48);
}

// On the triangle's plane: the single layer from a point inside, outside, and on an edge's line,
// against the polar-coordinate integral (the 1/r singularity integrated out analytically: each
// sub-triangle at x contributes the 1-D integral of its edge's distance rho(theta)).
double SingleLayerInPlane(const Vec3& x, const std::array<Vec3, 3>& p) {
  double sum = 0.0;
  const Vec3 n = Normal(p);
  for (int i = 0; i < 3; ++i) {
    const Vec3 a = p[i] - x, b = p[(i + 1) % 3] - x;
    // Signed: a sub-triangle (x, a, b) turning clockwise about n counts negative (x outside).
    const double sign = a.cross(b).dot(n) >= 0 ? 1.0 : -1.0;
    const double theta = std::atan2(a.cross(b).norm(), a.dot(b));
    const int m = 400;  // Gauss-Legendre on the angle (smooth integrand)
    std::vector<double> z(m), w(m);
    for (int k = 0; k < m; ++k) {  // midpoint-free Gauss via Newton, as in the library
      double t = std::cos(kPi * (k + 0.75) / (m + 0.5)), dp = 0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1, p1 = t;
        for (int j = 2; j <= m; ++j) {
          const double p2 = ((2 * j - 1) * t * p1 - (j - 1) * p0) / j;
          p0 = p1;
          p1 = p2;
        }
        dp = m * (t * p1 - p0) / (t * t - 1);
        const double dt = p1 / dp;
        t -= dt;
        if (std::abs(dt) < 1e-16) break;
      }
      z[k] = 0.5 * (1 + t);
      w[k] = 1.0 / ((1 - t * t) * dp * dp);
    }
    // rho(phi) along the direction rotated by phi from a toward b: the distance to the line ab.
    const Vec3 e1 = a.normalized(), e2 = (b - b.dot(e1) * e1).normalized();
    double s = 0.0;
    for (int k = 0; k < m; ++k) {
      const double phi = theta * z[k];
      const Vec3 dir = std::cos(phi) * e1 + std::sin(phi) * e2;
      // Solve x + rho dir on the line a + t (b - a): in the plane spanned by e1, e2.
      const Vec3 ab = b - a;
      const double det = dir.dot(e1) * ab.dot(e2) - dir.dot(e2) * ab.dot(e1);
      const double rho = (a.dot(e1) * ab.dot(e2) - a.dot(e2) * ab.dot(e1)) / det;
      s += w[k] * theta * rho;
    }
    sum += sign * s;
  }
  return sum / (4 * kPi);
}

TEST(TriangleLayers, SelfAndInPlaneValuesAreExact) {
  const Vec3 n = Normal(kTri), c = Centroid(kTri);
  const Vec3 outside = kTri[1] + 0.4 * (kTri[1] - c);
  for (const Vec3& x : {c, Vec3(0.7 * kTri[0] + 0.2 * kTri[1] + 0.1 * kTri[2]), outside}) {
    const Layers k = TriangleLayers(x, kTri);
    EXPECT_NEAR(k.single, SingleLayerInPlane(x, kTri), 1e-12);
    EXPECT_EQ(k.dbl, 0.0);
    // Continuous across the plane (S), jump of the solid angle (D): +1/2 above, -1/2 below.
    const double eps = 1e-7;
    EXPECT_NEAR(TriangleLayers(x + eps * n, kTri).single, k.single, 1e-6);
    if (x == c) {
      EXPECT_NEAR(TriangleLayers(x + eps * n, kTri).dbl, 0.5, 1e-6);
      EXPECT_NEAR(TriangleLayers(x - eps * n, kTri).dbl, -0.5, 1e-6);
    }
  }
}

// D = -n . grad_x S: the double layer is minus the single layer's derivative along the normal.
TEST(TriangleLayers, DoubleLayerIsTheNormalDerivativeOfTheSingleLayer) {
  const Vec3 n = Normal(kTri), c = Centroid(kTri);
  for (const Vec3& x : {Vec3(c + 0.3 * n), Vec3(c + Vec3(0.8, 0.1, 0.0) - 0.2 * n),
                        Vec3(kTri[2] + Vec3(0.1, 0.2, 0.05))}) {
    const double h = 1e-5;
    const double dS =
        (TriangleLayers(x + h * n, kTri).single - TriangleLayers(x - h * n, kTri).single) / (2 * h);
    EXPECT_NEAR(TriangleLayers(x, kTri).dbl, -dS, 1e-8);
  }
}

// Over a closed surface with normals out of its volume, the double layer sums to -1 inside and
// to 0 outside (Gauss); the cube's 12 triangles.
// The double layer alone (the compressed solve's) is the same number as the pair's, on and off
// the plane.
TEST(TriangleLayers, DoubleLayerAloneHasTheSameBits) {
  const std::array<Vec3, 3> p = {Vec3(0, 0, 0), Vec3(1.0, 0.1, 0), Vec3(0.3, 0.8, 0.05)};
  for (const Vec3& x : {Vec3(0.3, 0.2, 0.4), Vec3(-1.0, 2.0, -0.3), Vec3(0.4, 0.3, 0.0),
                        Vec3(5.0, 5.0, 1e-3), Vec3((p[0] + p[1] + p[2]) / 3.0)}) {
    EXPECT_EQ(TriangleDoubleLayer(x, p), TriangleLayers(x, p).dbl) << x.transpose();
  }
}

TEST(TriangleLayers, DoubleLayersOfAClosedSurfaceSumToMinusOneInside) {
  std::vector<std::array<Vec3, 3>> cube;
  const Vec3 corner[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                          {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                           {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  for (const auto& q : quads) {
    cube.push_back({corner[q[0]], corner[q[1]], corner[q[2]]});
    cube.push_back({corner[q[0]], corner[q[2]], corner[q[3]]});
  }
  for (const auto& [x, expected] :
       {std::pair{Vec3(0.3, 0.6, 0.2), -1.0}, std::pair{Vec3(0.99, 0.5, 0.5), -1.0},
        std::pair{Vec3(1.5, 0.2, 0.4), 0.0}, std::pair{Vec3(-3.0, 4.0, 2.0), 0.0}}) {
    double sum = 0.0;
    for (const auto& t : cube) sum += TriangleLayers(x, t).dbl;
    EXPECT_NEAR(sum, expected, 1e-13);
  }
}

}  // namespace
}  // namespace efish::bem3d
