// y (+)= alpha A x for a column-major matrix, built for AVX-512, AVX2 and the x86-64 baseline
// (target_clones; the loader picks the one the processor has). Eigen is built for the baseline
// here, so its products run on two-wide vectors; GMRES's products in the fast step are most of
// its iterations' work and gain from four-wide ones. Each y_i sums its terms in column order,
// one at a time, in both builds (no fused multiply-add): the same bits on any processor.
#pragma once

#include <Eigen/Core>

namespace efish::bem {

/// y = alpha A x (add = false) or y += alpha A x (add = true), A rows x cols, leading dimension
/// lda; the terms of y_i are added in column order: y_i + A_i0 (alpha x_0) + A_i1 (alpha x_1) ...
void Gemv(const double* A, int rows, int cols, int lda, const double* x, double alpha, double* y,
          bool add);
void Gemv(const float* A, int rows, int cols, int lda, const float* x, float alpha, float* y,
          bool add);

/// y = alpha A^T x (add = false) or y += alpha A^T x: y_j = [y_j +] alpha s_j, where s_j, the
/// dot product of column j with x, is summed in four partial sums (rows i = k mod 4 in sum k,
/// in order), added as (s_0 + s_1) + (s_2 + s_3), then the last rows % 4 terms in order. A
/// matrix stored as its transpose (the fast step's robot block, written row by row) multiplies
/// a vector this way on contiguous columns.
void GemvTransposed(const double* A, int rows, int cols, int lda, const double* x, double alpha,
                    double* y, bool add);

/// The same on Eigen matrices (sizes checked by the caller).
inline void Gemv(const Eigen::MatrixXd& A, const Eigen::VectorXd& x, double alpha,
                 Eigen::VectorXd& y, bool add) {
  Gemv(A.data(), static_cast<int>(A.rows()), static_cast<int>(A.cols()),
       static_cast<int>(A.outerStride()), x.data(), alpha, y.data(), add);
}
inline void Gemv(const Eigen::MatrixXf& A, const Eigen::VectorXf& x, float alpha,
                 Eigen::VectorXf& y, bool add) {
  Gemv(A.data(), static_cast<int>(A.rows()), static_cast<int>(A.cols()),
       static_cast<int>(A.outerStride()), x.data(), alpha, y.data(), add);
}

/// y (+)= alpha A^T x on an Eigen matrix.
inline void GemvTransposed(const Eigen::MatrixXd& A, const Eigen::VectorXd& x, double alpha,
                           Eigen::VectorXd& y, bool add) {
  GemvTransposed(A.data(), static_cast<int>(A.rows()), static_cast<int>(A.cols()),
                 static_cast<int>(A.outerStride()), x.data(), alpha, y.data(), add);
}

}  // namespace efish::bem
