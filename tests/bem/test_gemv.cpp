// The fast step's matrix-vector products (lib/bem/src/gemv.h) against the plain loop they must
// equal bit for bit (each y_i summed in column order), and against Eigen's product.
#include "gemv.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>

namespace efish::bem {
namespace {

template <class T>
void CheckGemv(int rows, int cols, int lda, T alpha, bool add) {
  std::mt19937 rng(rows * 131 + cols * 7 + lda);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<T> A(static_cast<std::size_t>(lda) * cols), x(cols), y0(rows);
  for (auto& v : A) v = static_cast<T>(u(rng) * std::exp(3 * u(rng)));
  for (auto& v : x) v = static_cast<T>(u(rng));
  for (auto& v : y0) v = static_cast<T>(u(rng));
  std::vector<T> y = y0, plain(rows);
  Gemv(A.data(), rows, cols, lda, x.data(), alpha, y.data(), add);
  long differ = 0;
  double worst = 0.0;
  for (int i = 0; i < rows; ++i) {
    T s = add ? y0[i] : T(0);
    double exact = add ? static_cast<double>(y0[i]) : 0.0, scale = std::abs(exact);
    for (int j = 0; j < cols; ++j) {
      const T a = A[static_cast<std::size_t>(j) * lda + i];
      s += a * (alpha * x[j]);
      exact += static_cast<double>(a) * static_cast<double>(alpha) * static_cast<double>(x[j]);
      scale += std::abs(static_cast<double>(a) * static_cast<double>(x[j]));
    }
    differ += s != y[i];
    worst = std::max(worst, std::abs(static_cast<double>(y[i]) - exact) / scale);
  }
  EXPECT_EQ(differ, 0) << rows << " x " << cols << " (lda " << lda << ")";
  EXPECT_LT(worst, 4 * cols * std::numeric_limits<T>::epsilon());
}

TEST(Gemv, EqualsThePlainColumnOrderLoopBitForBit) {
  for (int rows : {1, 3, 8, 37, 246})
    for (int cols : {1, 4, 5, 23, 90}) {
      CheckGemv<double>(rows, cols, rows, 1.0, false);
      CheckGemv<double>(rows, cols, rows + 3, -1.0, true);
      CheckGemv<float>(rows, cols, rows, 1.0f, false);
      CheckGemv<float>(rows, cols, rows + 1, 0.5f, true);
    }
}

TEST(Gemv, AgreesWithEigensProduct) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(131, 77);
  const Eigen::VectorXd x = Eigen::VectorXd::Random(77);
  Eigen::VectorXd y = Eigen::VectorXd::Random(131);
  const Eigen::VectorXd expected = y - A * x;
  Gemv(A, x, -1.0, y, true);
  EXPECT_LT((y - expected).norm(), 1e-13 * expected.norm());
  Eigen::VectorXd z(131);
  Gemv(A, x, 1.0, z, false);
  EXPECT_LT((z - A * x).norm(), 1e-13 * (A * x).norm());
}

}  // namespace
}  // namespace efish::bem
