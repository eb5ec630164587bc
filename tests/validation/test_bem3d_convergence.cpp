// Observed orders of the 3-D BEM against the sphere and spheroid solutions (label: convergence).
#include <gtest/gtest.h>

#include <cmath>

#include "efish/core/types.h"
#include "efish/validation/bem3d_convergence.h"

namespace efish::validation {
namespace {

const std::vector<CaseStudy>& Studies() {
  static const std::vector<CaseStudy> studies = RunBem3dConvergence();
  return studies;
}

TEST(Bem3dConvergence, CurrentsAndPotentialsConvergeAtSecondOrder) {
  ASSERT_EQ(Studies().size(), 6u);
  for (const auto& s : Studies()) {
    EXPECT_FALSE(s.exact) << s.name;
    EXPECT_GE(s.order_fitted, 1.9) << s.name << " fitted on " << s.order_quantity;
    // ... on the finest pair too, and on every current the case has.
    ASSERT_GE(s.orders_pairwise.size(), 2u);
    EXPECT_GE(s.orders_pairwise.back(), 1.9) << s.name;
    if (!s.error_current.empty()) {
      EXPECT_EQ(s.order_quantity, "current") << s.name;
      EXPECT_LT(s.error_current.back(), 3e-3) << s.name;  // 32 rings: 0.2 % or better
    }
  }
}

TEST(Bem3dConvergence, ReferenceFormulas) {
  // Far apart, two spheres at +-V carry 4 pi gamma a V (1 + a/d + ...); near, more.
  const double a = 0.01;
  EXPECT_NEAR(TwoSpheresCurrent(a, 1000 * a, 1.0, 1.0) / (4 * kPi * a), 1.001, 1e-5);
  EXPECT_GT(TwoSpheresCurrent(a, 4 * a, 1.0, 1.0) / (4 * kPi * a), 1.25);
  // The depolarisation factors of docs/physics.md: 0.17356 at a/b = 2, 0.05582 at 5; a sphere's
  // is 1/3 (the limit b -> a).
  EXPECT_NEAR(ProlateDepolarisation(2.0, 1.0), 0.17356, 5e-6);
  EXPECT_NEAR(ProlateDepolarisation(5.0, 1.0), 0.05582, 5e-6);
  EXPECT_NEAR(ProlateDepolarisation(1.0, 0.9999), 1.0 / 3, 1e-4);
}

}  // namespace
}  // namespace efish::validation
