// The fast step's dense products and its LU, on an Eigen built for AVX2 with fused
// multiply-adds where the processor has them, else on the baseline Eigen the rest of efish
// uses (docs/bem.md, "Dense kernels"). Column-major doubles; serial (the callers share the
// work among threads by column blocks). The bits depend on which build runs, not on threads.
#pragma once

namespace efish::bem::dense {

/// C = alpha op(A) op(B) + (accumulate ? C : 0), op(A) m x k, op(B) k x n, leading dimensions
/// of A, B and C as stored (op(X) = X^T when transX).
void Gemm(int m, int n, int k, double alpha, const double* A, int lda, bool transA, const double* B,
          int ldb, bool transB, double* C, int ldc, bool accumulate);

/// Solves S y = b (S n x n, column-major, leading dimension n) by LU with partial pivoting, and
/// writes S^-1 in single precision (column-major, n x n) when inverse is not null.
void LuSolve(int n, const double* S, const double* b, double* y, float* inverse);

/// True where the AVX2 + FMA build runs (the processor has both).
bool Accelerated();

}  // namespace efish::bem::dense

// The two builds themselves (dense.cpp, dense_avx2.cpp), for the tests; call dense_avx2's only
// where dense::Accelerated().
namespace efish::bem::dense_baseline {
void Gemm(int m, int n, int k, double alpha, const double* A, int lda, bool transA, const double* B,
          int ldb, bool transB, double* C, int ldc, bool accumulate);
void LuSolve(int n, const double* S, const double* b, double* y, float* inverse);
}  // namespace efish::bem::dense_baseline
namespace efish::bem::dense_avx2 {
void Gemm(int m, int n, int k, double alpha, const double* A, int lda, bool transA, const double* B,
          int ldb, bool transB, double* C, int ldc, bool accumulate);
void LuSolve(int n, const double* S, const double* b, double* y, float* inverse);
}  // namespace efish::bem::dense_avx2
