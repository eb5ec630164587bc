// Small statistics the studies report.
#pragma once

#include <algorithm>
#include <cmath>

namespace efish {

struct Interval {
  double lo = 0.0, hi = 0.0;
};

/// The Wilson score interval of a binomial proportion: `successes` of `trials` (> 0), at the
/// normal quantile z (1.96: 95 %). Unlike the normal approximation it stays inside [0, 1] and is
/// not empty at 0 or n successes.
inline Interval WilsonInterval(int successes, int trials, double z = 1.959963984540054) {
  const double n = trials, p = successes / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

}  // namespace efish
