// The manufactured solution on the robot with the paper's hemispherical electrodes (long: label
// validation, run by `ctest --preset validation`; `efish convergence bem3d` reports it too).
#include <gtest/gtest.h>

#include <cstdio>

#include "efish/validation/bem3d_convergence.h"

namespace efish::validation {
namespace {

// Robot elements 15, 10, 7.5 mm, electrode elements 7.5, 5, 3.75 mm. Measured: errors 4.0e-2,
// 1.9e-2, 1.6e-2, fitted order 1.32 against the expected 1 (a polyhedral surface with edges),
// the last pair slower (0.55) than the first; the fin electrodes e4, e5 carry the largest error.
TEST(Bem3dConvergence, ManufacturedRobotWithHemisphericalElectrodes) {
  Bem3dConvergenceOptions o;
  o.include_analytic = false;
  o.include_manufactured = false;
  o.include_hemisphere_robot = true;
  const auto studies = RunBem3dConvergence(o);
  ASSERT_EQ(studies.size(), 1u);
  const CaseStudy& s = studies[0];
  std::printf("%s: fitted order %.2f, current errors", s.name.c_str(), s.order_fitted);
  for (double e : s.error_current) std::printf(" %.3g", e);
  std::printf(", potential errors");
  for (double e : s.error_potential) std::printf(" %.3g", e);
  std::printf(", triangles");
  for (int n : s.n) std::printf(" %d", n);
  std::printf("\n");
  EXPECT_EQ(s.order_quantity, "current");
  EXPECT_GE(s.order_fitted, s.expected_order - 0.1);
  for (std::size_t i = 0; i + 1 < s.error_current.size(); ++i)
    EXPECT_LT(s.error_current[i + 1], s.error_current[i]) << i;
  EXPECT_LT(s.error_potential.back(), 0.7 * s.error_potential.front());
}

}  // namespace
}  // namespace efish::validation
