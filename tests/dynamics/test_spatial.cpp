#include "efish/dynamics/spatial.h"

#include <gtest/gtest.h>

#include <random>

#include "efish_testing.h"

namespace efish::dynamics {
namespace {

Transform RandomTransform(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
  return {q.normalized().toRotationMatrix(), Vec3(u(rng), u(rng), u(rng))};
}

Vec6 RandomVec6(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Vec6 v;
  for (int i = 0; i < 6; ++i) v(i) = u(rng);
  return v;
}

TEST(Spatial, TransformActionsMatchTheirMatrices) {
  std::mt19937 rng(1);
  for (int k = 0; k < 20; ++k) {
    const Transform X = RandomTransform(rng), Y = RandomTransform(rng);
    const Vec6 m = RandomVec6(rng), f = RandomVec6(rng);
    EXPECT_ALL_NEAR(X.Apply(m), X.Matrix() * m, 1e-14);
    EXPECT_ALL_NEAR(X.ApplyTransposeForce(f), X.Matrix().transpose() * f, 1e-14);
    EXPECT_ALL_NEAR((X * Y).Matrix(), X.Matrix() * Y.Matrix(), 1e-13);
    EXPECT_ALL_NEAR(X.Inverse().Matrix() * X.Matrix(), Mat6::Identity(), 1e-13);
    // Power is invariant: f . m in either frame.
    EXPECT_NEAR(f.dot(X.Apply(m)), X.ApplyTransposeForce(f).dot(m), 1e-14);
  }
}

TEST(Spatial, CrossProductsMatchTheirMatrices) {
  std::mt19937 rng(2);
  for (int k = 0; k < 20; ++k) {
    const Vec6 v = RandomVec6(rng), m = RandomVec6(rng);
    EXPECT_ALL_NEAR(CrossMotion(v, m), Crm(v) * m, 1e-15);
    EXPECT_ALL_NEAR(CrossForce(v, m), Crf(v) * m, 1e-15);
    EXPECT_NEAR(CrossForce(v, m).dot(v), 0.0, 1e-15);  // v x* (I v) does no work on v
  }
}

TEST(Spatial, InertiaOfABoxAboutAnOffsetPoint) {
  const double m = 2.0;
  const Vec3 c(0.1, -0.2, 0.05), size(0.3, 0.2, 0.1);
  const Mat6 I = SpatialInertia(m, c, BoxInertia(m, size));
  EXPECT_ALL_NEAR(I, I.transpose(), 0.0);
  // Kinetic energy of a pure translation = m v^2 / 2; of a rotation about the origin by the
  // parallel-axis theorem.
  Vec6 v = Vec6::Zero();
  v.tail<3>() = Vec3(1, 2, 3);
  EXPECT_NEAR(0.5 * v.dot(I * v), 0.5 * m * 14.0, 1e-14);
  v.setZero();
  v(2) = 1.0;  // about z through the origin
  const double Izz = m / 12 * (0.09 + 0.04) + m * (c.x() * c.x() + c.y() * c.y());
  EXPECT_NEAR(v.dot(I * v), Izz, 1e-14);
}

}  // namespace
}  // namespace efish::dynamics
