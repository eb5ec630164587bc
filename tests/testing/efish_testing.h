// Test helpers: Eigen-aware near-equality that prints both sides and the worst entry.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>

namespace efish::testing {

/// max |a - b| <= abs_tol + rel_tol * max|b|, elementwise; prints both on failure.
template <class A, class B>
::testing::AssertionResult AllNear(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                   double abs_tol, double rel_tol = 0.0) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "shape mismatch: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  const double scale = b.size() ? b.cwiseAbs().maxCoeff() : 0.0;
  const double tol = abs_tol + rel_tol * scale;
  Eigen::Index r = 0, c = 0;
  const double err = a.size() ? (a - b).cwiseAbs().maxCoeff(&r, &c) : 0.0;
  if (err <= tol && std::isfinite(err)) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(17);
  os << "max |a-b| = " << err << " at (" << r << "," << c << ") > tol " << tol << "\n a =\n"
     << a << "\n b =\n"
     << b;
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace efish::testing

#define EXPECT_ALL_NEAR(a, b, tol) EXPECT_TRUE(::efish::testing::AllNear((a), (b), (tol)))
#define EXPECT_ALL_NEAR_REL(a, b, tol) EXPECT_TRUE(::efish::testing::AllNear((a), (b), 0.0, (tol)))
