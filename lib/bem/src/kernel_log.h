// The natural logarithm of the fast step's kernels (KernelRow's kAngleSeries path and the
// element tables' SeriesRow): written here, without a call or a branch for a positive normal
// argument, so that a loop of them runs on vectors (std::log is a scalar library call), and
// its bits are the same whichever loop or instruction set computes it (docs/bem.md, "The fast
// step"). Within one unit in the last place of the correctly rounded logarithm (the test
// KernelLog.IsWithinAnUlpOfTheLogarithm measures it against long double).
//
// x = 2^k m with m in [sqrt(1/2), sqrt(2)), f = m - 1 (exact), s = f / (2 + f):
//   ln(1 + f) = 2 atanh(s) = f - (f^2/2 - s (f^2/2 + R)),  R = sum_{j>=1} 2 s^(2j) / (2j + 1),
// the series to j = 9 (s^2 <= 0.0295: the next term is below 2^-53 of the result), and
// ln x = k ln2_hi + (ln(1 + f) + k ln2_lo), ln2_hi with 21 significant bits so that k ln2_hi is
// exact. Zero, negative, subnormal, infinite and NaN arguments are not covered: KernelLog hands
// them to std::log; a vector loop of KernelLogNormal fixes them up afterwards (IsLogNormal).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace efish::bem {

/// ln x for a positive normal finite x (anything else gives an unspecified number).
inline double KernelLogNormal(double x) {
  constexpr std::uint64_t kSqrtHalf = 0x3fe6a09e667f3bcdULL;  // the bits of sqrt(1/2)
  constexpr std::uint64_t kBias = 1023ULL << 52, kExponent = ~((1ULL << 52) - 1);
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  // The exponent k with x / 2^k in [sqrt(1/2), sqrt(2)): the bits of sqrt(2) are sqrt(1/2)'s
  // plus one in the exponent field, so the difference counts whole octaves; biased, it is
  // positive for every normal x, so only unsigned operations are needed (vectors of them exist
  // where signed 64-bit shifts and integer-to-double conversions do not).
  const std::uint64_t u = bits - kSqrtHalf + kBias;  // k + 1023 in its exponent field
  const double m = std::bit_cast<double>(bits - (u & kExponent) + kBias);
  const double kd = std::bit_cast<double>(0x4330000000000000ULL | (u >> 52)) - (0x1p52 + 1023.0);
  const double f = m - 1.0;
  const double s = f / (2.0 + f), z = s * s;
  const double R =
      z *
      (2.0 / 3 +
       z * (2.0 / 5 +
            z * (2.0 / 7 +
                 z * (2.0 / 9 +
                      z * (2.0 / 11 +
                           z * (2.0 / 13 + z * (2.0 / 15 + z * (2.0 / 17 + z * (2.0 / 19)))))))));
  const double hfsq = 0.5 * f * f;
  constexpr double kLn2Hi = 0x1.62e42p-1, kLn2Lo = 0x1.fdf473de6af28p-22;
  return kd * kLn2Hi + ((f - (hfsq - (s * (hfsq + R) + kd * kLn2Lo))));
}

/// Whether KernelLogNormal covers x (positive, normal, finite).
inline bool IsLogNormal(double x) {
  // & rather than &&: no branch, so that a loop testing it stays on vectors
  return (x >= std::numeric_limits<double>::min()) & (x <= std::numeric_limits<double>::max());
}

/// ln x for any x: KernelLogNormal where it covers x, std::log elsewhere.
inline double KernelLog(double x) {
  return IsLogNormal(x) ? KernelLogNormal(x) : std::log(x);
}

}  // namespace efish::bem
