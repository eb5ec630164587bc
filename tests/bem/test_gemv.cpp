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

// GemvTransposed against its rule written out: four partial sums by row modulo 4, then the
// last rows, then alpha.
void CheckGemvTransposed(int rows, int cols, int lda, double alpha, bool add) {
  std::mt19937 rng(rows * 17 + cols * 5 + lda);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> A(static_cast<std::size_t>(lda) * cols), x(rows), y0(cols);
  for (auto& v : A) v = u(rng) * std::exp(3 * u(rng));
  for (auto& v : x) v = u(rng);
  for (auto& v : y0) v = u(rng);
  std::vector<double> y = y0;
  GemvTransposed(A.data(), rows, cols, lda, x.data(), alpha, y.data(), add);
  long differ = 0;
  double worst = 0.0;
  for (int j = 0; j < cols; ++j) {
    const double* a = A.data() + static_cast<std::size_t>(j) * lda;
    double s[4] = {0.0, 0.0, 0.0, 0.0}, scale = 0.0;
    long double exact = 0.0L;
    const int body = rows - rows % 4;
    for (int i = 0; i < body; ++i) s[i % 4] += a[i] * x[i];
    double t = (s[0] + s[1]) + (s[2] + s[3]);
    for (int i = body; i < rows; ++i) t += a[i] * x[i];
    for (int i = 0; i < rows; ++i) {
      exact += static_cast<long double>(a[i]) * x[i];
      scale += std::abs(a[i] * x[i]);
    }
    const double expected = add ? y0[j] + alpha * t : alpha * t;
    differ += expected != y[j];
    const double truth = static_cast<double>((add ? y0[j] : 0.0L) + alpha * exact);
    worst = std::max(worst, std::abs(y[j] - truth) / (scale + std::abs(add ? y0[j] : 0.0)));
  }
  EXPECT_EQ(differ, 0) << rows << " x " << cols << " (lda " << lda << ")";
  EXPECT_LT(worst, 4 * rows * std::numeric_limits<double>::epsilon());
}

TEST(Gemv, TransposedEqualsItsFourPartialSumsBitForBit) {
  for (int rows : {1, 3, 4, 8, 37, 311})
    for (int cols : {1, 3, 4, 5, 23, 90}) {
      CheckGemvTransposed(rows, cols, rows, 1.0, false);
      CheckGemvTransposed(rows, cols, rows + 3, -1.0, true);
    }
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(131, 77);
  const Eigen::VectorXd x = Eigen::VectorXd::Random(131);
  Eigen::VectorXd y(77);
  GemvTransposed(A, x, 1.0, y, false);
  EXPECT_LT((y - A.transpose() * x).norm(), 1e-13 * (A.transpose() * x).norm());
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
