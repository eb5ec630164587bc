#include "gemv.h"

namespace efish::bem {

namespace {

template <class T>
__attribute__((always_inline)) inline void GemvImpl(const T* A, int rows, int cols, int lda,
                                                    const T* x, T alpha, T* y, bool add) {
  if (!add) {
    for (int i = 0; i < rows; ++i) y[i] = T(0);
  }
  int j = 0;
  // Four columns per pass over y; the four terms of y_i still go in one after the other.
  for (; j + 4 <= cols; j += 4) {
    const T x0 = alpha * x[j], x1 = alpha * x[j + 1], x2 = alpha * x[j + 2], x3 = alpha * x[j + 3];
    const T* a0 = A + static_cast<std::ptrdiff_t>(j) * lda;
    const T *a1 = a0 + lda, *a2 = a1 + lda, *a3 = a2 + lda;
#pragma omp simd
    for (int i = 0; i < rows; ++i) {
      T s = y[i];
      s += a0[i] * x0;
      s += a1[i] * x1;
      s += a2[i] * x2;
      s += a3[i] * x3;
      y[i] = s;
    }
  }
  for (; j < cols; ++j) {
    const T xj = alpha * x[j];
    const T* a = A + static_cast<std::ptrdiff_t>(j) * lda;
#pragma omp simd
    for (int i = 0; i < rows; ++i) y[i] += a[i] * xj;
  }
}

}  // namespace

__attribute__((target_clones("avx2", "default"))) void Gemv(const double* A, int rows, int cols,
                                                            int lda, const double* x, double alpha,
                                                            double* y, bool add) {
  GemvImpl(A, rows, cols, lda, x, alpha, y, add);
}

__attribute__((target_clones("avx2", "default"))) void Gemv(const float* A, int rows, int cols,
                                                            int lda, const float* x, float alpha,
                                                            float* y, bool add) {
  GemvImpl(A, rows, cols, lda, x, alpha, y, add);
}

}  // namespace efish::bem
