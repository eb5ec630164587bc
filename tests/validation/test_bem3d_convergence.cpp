// Observed orders of the 3-D BEM against the sphere and spheroid solutions and two manufactured
// solutions in a box tank (label: convergence).
#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>

#include "efish/core/types.h"
#include "efish/validation/bem3d_convergence.h"

namespace efish::validation {
namespace {

// Each test runs in its own process under ctest: each solves only the cases it checks.
std::vector<CaseStudy> Studies(bool manufactured) {
  Bem3dConvergenceOptions o;
  o.include_analytic = !manufactured;
  o.include_manufactured = manufactured;
  o.include_hemisphere_robot = false;  // long: test_bem3d_hemisphere_robot.cpp (validation)
  return RunBem3dConvergence(o);
}

// A case on the compressed solve has the dense path's errors to well within their size: its
// currents agree with the dense ones to about 1e-7 (docs/bem3d.md), the errors are 1e-3 or more.
void ExpectCompressedLikeDense(const std::vector<CaseStudy>& studies) {
  int pairs = 0;
  for (const auto& c : studies) {
    const std::string suffix = "_compressed";
    if (c.name.size() <= suffix.size() || c.name.substr(c.name.size() - suffix.size()) != suffix)
      continue;
    for (const auto& d : studies) {
      if (d.name != c.name.substr(0, c.name.size() - suffix.size())) continue;
      ++pairs;
      ASSERT_EQ(c.error_current.size(), d.error_current.size()) << c.name;
      for (std::size_t k = 0; k < d.error_current.size(); ++k)
        EXPECT_NEAR(c.error_current[k], d.error_current[k], 1e-3 * d.error_current[k]) << c.name;
      ASSERT_EQ(c.error_potential.size(), d.error_potential.size()) << c.name;
      for (std::size_t k = 0; k < d.error_potential.size(); ++k)
        EXPECT_NEAR(c.error_potential[k], d.error_potential[k], 1e-2 * d.error_potential[k])
            << c.name;
    }
  }
  EXPECT_EQ(2 * pairs, static_cast<int>(studies.size()));
}

TEST(Bem3dConvergence, CurrentsAndPotentialsConvergeAtSecondOrder) {
  const std::vector<CaseStudy> studies = Studies(false);
  ASSERT_EQ(studies.size(), 12u);  // six cases, dense and compressed
  ExpectCompressedLikeDense(studies);
  for (const auto& s : studies) {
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

// The manufactured solutions on the robot and on a column in a box tank: the electrodes'
// currents against the exact fluxes through their triangles, at robot elements of 15, 10 and
// 7.5 mm (measured: 1.71, errors 2.2e-2 -> 6.6e-3) and column elements of 20, 13 and 10 mm
// (1.92, 5.7e-3 -> 1.5e-3), above the first order that constant elements guarantee on surfaces
// with edges; the pointwise potential decreases too.
TEST(Bem3dConvergence, ManufacturedRobotAndColumnInATank) {
  int found = 0;
  const std::vector<CaseStudy> studies = Studies(true);
  ExpectCompressedLikeDense(studies);
  for (const auto& s : studies) {
    ++found;
    std::printf("%s: fitted order %.2f, current errors", s.name.c_str(), s.order_fitted);
    for (double e : s.error_current) std::printf(" %.3g", e);
    std::printf("\n");
    EXPECT_EQ(s.order_quantity, "current") << s.name;
    EXPECT_GE(s.order_fitted, s.expected_order - 0.1) << s.name;
    EXPECT_GE(s.order_fitted, 1.5) << s.name;
    EXPECT_LT(s.error_current.back(),
              s.name.rfind("manufactured_robot_in_tank", 0) == 0 ? 1e-2 : 2e-3)
        << s.name;
    EXPECT_LT(s.error_potential.back(), 0.7 * s.error_potential.front()) << s.name;
  }
  EXPECT_EQ(found, 4);  // robot and column, dense and compressed
}

// Kelvin's images for two equal spheres at +V and -V, centres d apart: a point charge q at
// distance x from sphere 1's centre (toward sphere 2) has, by the antisymmetry, a mirror charge -q
// at x from sphere 2's centre, whose image in sphere 1 is +q a / (d - x) at a^2 / (d - x). The
// charge on sphere 1 is the sum, from 4 pi a V at its centre: another algorithm than the
// bispherical series of TwoSpheresCurrent (Smythe's coefficients), converging to the same value.
double TwoSpheresByImages(double a, double d) {
  double q = 4 * kPi * a, x = 0.0, total = 0.0;
  for (int k = 0; k < 400 && q > 1e-18 * total; ++k) {
    total += q;
    q *= a / (d - x);
    x = a * a / (d - x);
  }
  return total;
}

TEST(Bem3dConvergence, ReferenceFormulas) {
  // Far apart, two spheres at +-V carry 4 pi gamma a V (1 + a/d + ...); near, more: the series
  // against the images at separations from touching-close to far (1.3411 at d = 4a).
  const double a = 0.01;
  EXPECT_NEAR(TwoSpheresCurrent(a, 1000 * a, 1.0, 1.0) / (4 * kPi * a), 1.001, 1e-5);
  for (double d : {2.2 * a, 3 * a, 4 * a, 10 * a}) {
    const double images = TwoSpheresByImages(a, d);
    EXPECT_NEAR(TwoSpheresCurrent(a, d, 1.0, 1.0) / images, 1.0, 1e-12) << d / a;
  }
  EXPECT_NEAR(TwoSpheresByImages(a, 4 * a) / (4 * kPi * a), 1.3411, 5e-5);
  // The depolarisation factors of docs/physics.md: 0.17356 at a/b = 2, 0.05582 at 5; a sphere's
  // is 1/3 (the limit b -> a).
  EXPECT_NEAR(ProlateDepolarisation(2.0, 1.0), 0.17356, 5e-6);
  EXPECT_NEAR(ProlateDepolarisation(5.0, 1.0), 0.05582, 5e-6);
  EXPECT_NEAR(ProlateDepolarisation(1.0, 0.9999), 1.0 / 3, 1e-4);
}

}  // namespace
}  // namespace efish::validation
