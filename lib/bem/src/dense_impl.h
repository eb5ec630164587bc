// dense.h's functions on whichever Eigen the including file has: included by dense.cpp (the
// baseline build) and by dense_avx2.cpp (its own Eigen, renamed, built for AVX2 + FMA), each
// in its own namespace. No include guard: each includer defines EFISH_DENSE_NAMESPACE.
#include <Eigen/Core>
#include <Eigen/LU>

namespace efish::bem::EFISH_DENSE_NAMESPACE {

void Gemm(int m, int n, int k, double alpha, const double* A, int lda, bool transA, const double* B,
          int ldb, bool transB, double* C, int ldc, bool accumulate) {
  using Map = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
  const Map a(A, transA ? k : m, transA ? m : k, Eigen::OuterStride<>(lda));
  const Map b(B, transB ? n : k, transB ? k : n, Eigen::OuterStride<>(ldb));
  Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> c(C, m, n, Eigen::OuterStride<>(ldc));
  if (!accumulate) c.setZero();
  if (!transA && !transB) c.noalias() += alpha * a * b;
  if (!transA && transB) c.noalias() += alpha * a * b.transpose();
  if (transA && !transB) c.noalias() += alpha * a.transpose() * b;
  if (transA && transB) c.noalias() += alpha * a.transpose() * b.transpose();
}

void LuSolve(int n, const double* S, const double* b, double* y, float* inverse) {
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Eigen::Map<const Eigen::MatrixXd>(S, n, n));
  Eigen::Map<Eigen::VectorXd>(y, n) = lu.solve(Eigen::Map<const Eigen::VectorXd>(b, n));
  if (inverse) Eigen::Map<Eigen::MatrixXf>(inverse, n, n) = lu.inverse().cast<float>();
}

}  // namespace efish::bem::EFISH_DENSE_NAMESPACE
