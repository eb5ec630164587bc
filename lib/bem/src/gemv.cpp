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

// Four columns at a time (x read once for the four), each column's dot product in four partial
// sums held as one four-lane vector (GCC's vector extension: one AVX2 register, or two SSE2
// ones in the baseline build; lane by lane the same operations, so both builds give the same
// bits).
using Lanes = double __attribute__((vector_size(32)));

// lanes = p[0..3] (unaligned; by reference, not returned: no vector in a function's ABI)
__attribute__((always_inline)) inline void LoadLanes(const double* p, Lanes& lanes) {
  __builtin_memcpy(&lanes, p, sizeof lanes);
}

__attribute__((always_inline)) inline void GemvTransposedImpl(const double* A, int rows, int cols,
                                                              int lda, const double* x,
                                                              double alpha, double* y, bool add) {
  const int body = rows - rows % 4;
  auto finish = [&](int j, const Lanes& s) {
    const double* a = A + static_cast<std::ptrdiff_t>(j) * lda;
    double t = (s[0] + s[1]) + (s[2] + s[3]);
    for (int i = body; i < rows; ++i) t += a[i] * x[i];
    y[j] = add ? y[j] + alpha * t : alpha * t;
  };
  int j = 0;
  for (; j + 4 <= cols; j += 4) {
    const double* a0 = A + static_cast<std::ptrdiff_t>(j) * lda;
    const double *a1 = a0 + lda, *a2 = a1 + lda, *a3 = a2 + lda;
    Lanes s0 = {}, s1 = {}, s2 = {}, s3 = {};
    for (int i = 0; i < body; i += 4) {
      Lanes xi, v0, v1, v2, v3;
      LoadLanes(x + i, xi);
      LoadLanes(a0 + i, v0);
      LoadLanes(a1 + i, v1);
      LoadLanes(a2 + i, v2);
      LoadLanes(a3 + i, v3);
      s0 += v0 * xi;
      s1 += v1 * xi;
      s2 += v2 * xi;
      s3 += v3 * xi;
    }
    finish(j, s0);
    finish(j + 1, s1);
    finish(j + 2, s2);
    finish(j + 3, s3);
  }
  for (; j < cols; ++j) {
    const double* a = A + static_cast<std::ptrdiff_t>(j) * lda;
    Lanes s = {};
    for (int i = 0; i < body; i += 4) {
      Lanes xi, v;
      LoadLanes(x + i, xi);
      LoadLanes(a + i, v);
      s += v * xi;
    }
    finish(j, s);
  }
}

}  // namespace

__attribute__((target_clones("avx512f", "avx2", "default"))) void GemvTransposed(
    const double* A, int rows, int cols, int lda, const double* x, double alpha, double* y,
    bool add) {
  GemvTransposedImpl(A, rows, cols, lda, x, alpha, y, add);
}

__attribute__((target_clones("avx512f", "avx2", "default"))) void Gemv(const double* A, int rows,
                                                                       int cols, int lda,
                                                                       const double* x,
                                                                       double alpha, double* y,
                                                                       bool add) {
  GemvImpl(A, rows, cols, lda, x, alpha, y, add);
}

__attribute__((target_clones("avx512f", "avx2", "default"))) void Gemv(const float* A, int rows,
                                                                       int cols, int lda,
                                                                       const float* x, float alpha,
                                                                       float* y, bool add) {
  GemvImpl(A, rows, cols, lda, x, alpha, y, add);
}

}  // namespace efish::bem
