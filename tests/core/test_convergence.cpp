#include "efish/core/convergence.h"

#include <gtest/gtest.h>

#include <cmath>

#include "efish/core/error.h"

namespace efish {
namespace {

TEST(Convergence, RecoversKnownOrder) {
  ConvergenceStudy s;
  for (double h : {0.1, 0.05, 0.025, 0.0125})
    s.Add(h, 3.0 * std::pow(h, 2.0) + 0.1 * std::pow(h, 3));
  const auto p = s.PairwiseOrders();
  ASSERT_EQ(p.size(), 3u);
  for (double pi : p) EXPECT_NEAR(pi, 2.0, 0.05);
  EXPECT_LT(p[2], p[0]);  // approaches 2 from above as the positive h^3 term fades
  EXPECT_NEAR(s.FittedOrder(), 2.0, 0.05);
  EXPECT_NEAR(s.FittedOrder(2), p[2], 1e-12);  // two levels: the fit is the pairwise order
}

TEST(Convergence, ExactPowerLaw) {
  ConvergenceStudy s;
  for (int n : {8, 16, 32}) s.Add(1.0 / n, std::pow(1.0 / n, 3.0));
  EXPECT_NEAR(s.FittedOrder(), 3.0, 1e-12);
}

TEST(Convergence, RejectsBadInput) {
  ConvergenceStudy s;
  EXPECT_THROW(s.Add(0.0, 1.0), InternalError);
  EXPECT_THROW(s.Add(0.1, NAN), InternalError);
  s.Add(0.1, 1.0);
  EXPECT_THROW(s.FittedOrder(), InternalError);
}

}  // namespace
}  // namespace efish
