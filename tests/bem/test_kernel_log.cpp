// The fast step's logarithm (lib/bem/src/kernel_log.h) against the logarithm in long double:
// within one unit in the last place over the arguments the kernels meet (squared distances from
// 1e-300 to 1e300, and near 1 where ln x is small), exact at the powers of two, and std::log's
// answer where it does not cover the argument; and a row of the element table whose point sits
// on an element's end (the uncovered case of SeriesRow's vector loop) still equal to KernelRow.
#include "kernel_log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "efish/bem/solver.h"
#include "element_table.h"

namespace efish::bem {
namespace {

// |KernelLogNormal(x) - ln x| in units of the last place of ln x (ln x in long double).
double UlpError(double x) {
  const long double exact = std::log(static_cast<long double>(x));
  const double rounded = static_cast<double>(exact);
  const double ulp = std::nextafter(std::abs(rounded), std::numeric_limits<double>::infinity()) -
                     std::abs(rounded);
  return static_cast<double>(
      std::abs((static_cast<long double>(KernelLogNormal(x)) - exact) / ulp));
}

TEST(KernelLog, IsWithinAnUlpOfTheLogarithm) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> decade(-300.0, 300.0), octave(0.5, 2.0),
      near_one(-1e-3, 1e-3);
  double worst = 0.0;
  for (int i = 0; i < 3000000; ++i) {
    const double x = i % 3 == 0   ? std::pow(10.0, decade(rng))
                     : i % 3 == 1 ? octave(rng)
                                  : 1.0 + near_one(rng);
    if (x == 1.0) continue;
    worst = std::max(worst, UlpError(x));
  }
  std::printf("worst error of KernelLogNormal: %.3f ulp\n", worst);
  EXPECT_LT(worst, 1.0);
  // The ends of the normal range and the octave's edges.
  for (double x : {std::numeric_limits<double>::min(), std::numeric_limits<double>::max(),
                   std::sqrt(0.5), std::nextafter(std::sqrt(0.5), 0.0), std::sqrt(2.0),
                   std::nextafter(1.0, 0.0), std::nextafter(1.0, 2.0), 1e-16, 3.0}) {
    EXPECT_LT(UlpError(x), 1.0) << x;
  }
  for (int k = -1022; k <= 1023; ++k) {
    EXPECT_EQ(KernelLogNormal(std::ldexp(1.0, k)), static_cast<double>(k * std::log(2.0L))) << k;
  }
}

TEST(KernelLog, HandsWhatItDoesNotCoverToStdLog) {
  const double tiny = std::numeric_limits<double>::denorm_min(),
               inf = std::numeric_limits<double>::infinity();
  for (double x : {0.0, -0.0, tiny, 1e-310, inf}) {
    EXPECT_FALSE(IsLogNormal(x)) << x;
    EXPECT_EQ(KernelLog(x), std::log(x)) << x;
  }
  for (double x : {-1.0, -inf, std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_FALSE(IsLogNormal(x)) << x;
    EXPECT_TRUE(std::isnan(KernelLog(x))) << x;
  }
  EXPECT_TRUE(IsLogNormal(std::numeric_limits<double>::min()));
  EXPECT_TRUE(IsLogNormal(1.0));
}

// A collocation point on another boundary's vertex: the squared distance 0 is not covered, so
// SeriesRow's vector loop hands that row to its scalar pass; the row must still be
// KernelRow(kAngleSeries)'s to the bit (the -inf of std::log there, and the NaN it gives).
TEST(KernelLog, ARowThroughAVertexMatchesKernelRowBitForBit) {
  Mesh m;
  TaggedPolygon tank{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, {0, 0, 0, 0}, {}};
  AddPolygon(
      m, tank, true, [](int) { return ElementBc{}; }, Meshing{0.5}, "tank");
  TaggedPolygon body{{{0.25, -1}, {0.5, -0.5}, {0.0, -0.5}}, {0, 0, 0}, {}};
  AddPolygon(
      m, body, false, [](int) { return ElementBc{}; }, Meshing{1.0}, "body");
  const double ls = LogScaleOf(m);
  const int n = m.size();
  int l = -1;  // the tank element whose midpoint is the body's vertex
  for (int k = 0; k < m.boundaries[0].count; ++k)
    if (m.elements[k].Midpoint() == Vec2(0.25, -1)) l = k;
  ASSERT_GE(l, 0);
  ElementTable t;
  t.Assign(m, 0, n, ls);
  std::vector<double> Gk(n), Hk(n), Gt(n), Ht(n);
  KernelRow(m, l, 0, n, ls, Gk.data(), Hk.data(), KernelPath::kAngleSeries);
  SeriesRow(t, t.mx[l], t.my[l], l, 0, n, Gt.data(), Ht.data());
  auto same = [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); };
  int nonfinite = 0;
  for (int k = 0; k < n; ++k) {
    nonfinite += !std::isfinite(Gk[k]);
    EXPECT_TRUE(same(Gk[k], Gt[k])) << k << ": " << Gk[k] << " " << Gt[k];
    EXPECT_TRUE(same(Hk[k], Ht[k])) << k;
  }
  EXPECT_GT(nonfinite, 0);  // the row did meet the vertex
}

}  // namespace
}  // namespace efish::bem
