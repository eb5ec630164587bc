// The Wilson interval against values computed by hand from its formula, and its edges.
#include "efish/core/statistics.h"

#include <gtest/gtest.h>

namespace efish {
namespace {

TEST(Statistics, WilsonIntervalOfABinomialProportion) {
  // 8 of 10 at 95 %: centre (0.8 + 1.96^2 / 20) / (1 + 1.96^2 / 10) = 0.71674, half width
  // 1.96 / 1.38415 sqrt(0.016 + 0.0096037) = 0.22658.
  const Interval a = WilsonInterval(8, 10);
  EXPECT_NEAR(a.lo, 0.49016, 1e-4);
  EXPECT_NEAR(a.hi, 0.94332, 1e-4);
  // At 0 and n successes the interval is not empty (the normal approximation's would be).
  const Interval none = WilsonInterval(0, 10), all = WilsonInterval(10, 10);
  EXPECT_NEAR(none.lo, 0.0, 1e-12);
  EXPECT_NEAR(none.hi, 0.27753, 1e-4);
  EXPECT_NEAR(all.lo, 1.0 - 0.27753, 1e-4);
  EXPECT_NEAR(all.hi, 1.0, 1e-12);
  // More trials, narrower; always inside [0, 1] and around the proportion.
  const Interval b = WilsonInterval(80, 100);
  EXPECT_LT(b.hi - b.lo, a.hi - a.lo);
  EXPECT_LT(b.lo, 0.8);
  EXPECT_GT(b.hi, 0.8);
}

}  // namespace
}  // namespace efish
