#include "dense.h"

#include "efish/core/threads.h"

#define EFISH_DENSE_NAMESPACE dense_baseline
#include "dense_impl.h"

namespace efish::bem {

namespace dense {

bool Accelerated() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}

void Gemm(int m, int n, int k, double alpha, const double* A, int lda, bool transA, const double* B,
          int ldb, bool transB, double* C, int ldc, bool accumulate) {
  if (m <= 0 || n <= 0) return;
  const SerialProducts serial;  // the baseline Eigen's products would use the process's team
  (Accelerated() ? dense_avx2::Gemm : dense_baseline::Gemm)(m, n, k, alpha, A, lda, transA, B, ldb,
                                                            transB, C, ldc, accumulate);
}

void LuSolve(int n, const double* S, const double* b, double* y, float* inverse) {
  const SerialProducts serial;
  (Accelerated() ? dense_avx2::LuSolve : dense_baseline::LuSolve)(n, S, b, y, inverse);
}

}  // namespace dense
}  // namespace efish::bem
