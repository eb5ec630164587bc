// The fast step's dense kernels (lib/bem/src/dense.h): both builds against a plain triple loop,
// and the LU's solution and inverse.
#include "dense.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace efish::bem {
namespace {

using GemmFn = void (*)(int, int, int, double, const double*, int, bool, const double*, int, bool,
                        double*, int, bool);
using LuFn = void (*)(int, const double*, const double*, double*, float*);

struct Build {
  const char* name;
  GemmFn gemm;
  LuFn lu;
  bool available;
};

std::vector<Build> Builds() {
  return {{"baseline", dense_baseline::Gemm, dense_baseline::LuSolve, true},
          {"avx2", dense_avx2::Gemm, dense_avx2::LuSolve, dense::Accelerated()},
          {"dispatched", dense::Gemm, dense::LuSolve, true}};
}

Eigen::MatrixXd Random(int rows, int cols, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = u(rng);
  return m;
}

TEST(Dense, GemmMatchesTheTripleLoopInEveryLayout) {
  std::mt19937 rng(7);
  const int m = 37, n = 29, k = 53, pad = 5;  // sizes that are no multiple of a vector's width
  for (const Build& b : Builds()) {
    if (!b.available) continue;
    for (int ta = 0; ta < 2; ++ta) {
      for (int tb = 0; tb < 2; ++tb) {
        for (int acc = 0; acc < 2; ++acc) {
          // Stored with leading dimensions larger than the rows used.
          const Eigen::MatrixXd A = Random((ta ? k : m) + pad, ta ? m : k, rng);
          const Eigen::MatrixXd B = Random((tb ? n : k) + pad, tb ? k : n, rng);
          const Eigen::MatrixXd C0 = Random(m + pad, n, rng);
          Eigen::MatrixXd C = C0;
          const double alpha = -0.75;
          b.gemm(m, n, k, alpha, A.data(), static_cast<int>(A.rows()), ta, B.data(),
                 static_cast<int>(B.rows()), tb, C.data(), static_cast<int>(C.rows()), acc);
          double worst = 0.0;
          for (int j = 0; j < n; ++j) {
            for (int i = 0; i < m; ++i) {
              long double s = 0.0L;
              for (int l = 0; l < k; ++l)
                s += static_cast<long double>(ta ? A(l, i) : A(i, l)) * (tb ? B(j, l) : B(l, j));
              const long double want = alpha * s + (acc ? C0(i, j) : 0.0L);
              worst = std::max(worst, static_cast<double>(std::abs(C(i, j) - want)));
            }
            for (int i = m; i < m + pad; ++i) {
              ASSERT_EQ(C(i, j), C0(i, j)) << b.name << ": a row past m was written";
            }
          }
          EXPECT_LT(worst, 1e-13) << b.name << " transA " << ta << " transB " << tb << " acc "
                                  << acc;
        }
      }
    }
  }
}

TEST(Dense, LuSolvesAndInverts) {
  std::mt19937 rng(11);
  const int n = 61;
  Eigen::MatrixXd S = Random(n, n, rng);
  S.diagonal().array() += 4.0;
  const Eigen::VectorXd x = Random(n, 1, rng);
  const Eigen::VectorXd rhs = S * x;
  for (const Build& b : Builds()) {
    if (!b.available) continue;
    Eigen::VectorXd y(n);
    Eigen::MatrixXf inv(n, n);
    b.lu(n, S.data(), rhs.data(), y.data(), inv.data());
    EXPECT_LT((y - x).norm() / x.norm(), 1e-13) << b.name;
    const Eigen::MatrixXd e = inv.cast<double>() * S - Eigen::MatrixXd::Identity(n, n);
    EXPECT_LT(e.cwiseAbs().maxCoeff(), 1e-5) << b.name;  // single precision
    b.lu(n, S.data(), rhs.data(), y.data(), nullptr);    // without the inverse
    EXPECT_LT((y - x).norm() / x.norm(), 1e-13) << b.name;
  }
}

TEST(Dense, TheDispatchRunsTheBuildTheProcessorHas) {
  // The dispatched product is, to the bit, the AVX2 build's where the processor has AVX2 + FMA
  // and the baseline's elsewhere. On these sizes the two builds differ somewhere (FMA rounds
  // once where the baseline rounds the product and the sum), so the first check can fail.
  std::mt19937 rng(3);
  const int m = 64, n = 24, k = 300;
  const Eigen::MatrixXd A = Random(m, k, rng), B = Random(k, n, rng);
  Eigen::MatrixXd dispatched(m, n), baseline(m, n);
  dense::Gemm(m, n, k, 1.0, A.data(), m, false, B.data(), k, false, dispatched.data(), m, false);
  dense_baseline::Gemm(m, n, k, 1.0, A.data(), m, false, B.data(), k, false, baseline.data(), m,
                       false);
  if (dense::Accelerated()) {
    Eigen::MatrixXd avx2(m, n);
    dense_avx2::Gemm(m, n, k, 1.0, A.data(), m, false, B.data(), k, false, avx2.data(), m, false);
    EXPECT_NE(avx2, baseline);
    EXPECT_EQ(dispatched, avx2);
  } else {
    EXPECT_EQ(dispatched, baseline);
  }
}

}  // namespace
}  // namespace efish::bem
