// The compressed solve of the 3-D BEM (docs/bem3d.md "The compressed solve"): the single and
// double layers as hierarchical matrices (efish/hmatrix), the system of efish/bem3d/solver.h
// applied through them, restarted GMRES (efish/core/gmres.h) preconditioned by the near field
// on clusters of the triangle tree (a block-diagonal LU with the global unknowns bordered).
// Memory and work O(N log N) instead of the dense path's 8 N^2 bytes and N^3 / 3 flops.
#pragma once

#include <cstddef>
#include <memory>

#include "efish/bem3d/solver.h"
#include "efish/hmatrix/hmatrix.h"

namespace efish::bem3d {

struct CompressOptions {
  /// Tolerance, admissibility, leaf size, float factors (at tolerances >= 1e-6). At 1e-6 the
  /// default robot's currents in its tank are within 4e-7 of the dense solve's (docs/bem3d.md
  /// "The compressed solve").
  hmatrix::Options hmatrix{
      .tolerance = 1e-6, .admissibility = 1.5, .leaf_size = 32, .single_precision_factors = true};
  int precondition_size = 256;     ///< triangles per block of the preconditioner (>= leaf size)
  double gmres_tolerance = 1e-10;  ///< relative residual
  int gmres_restart = 80;
  int gmres_max_iterations = 800;
};

struct CompressedStats {
  int triangles = 0, unknowns = 0;
  int iterations = 0, cycles = 0;
  double residual = 0.0;          ///< |b - A x| / |b| (of the compressed operator)
  double initial_residual = 0.0;  ///< of the guess
  bool converged = false;
  std::size_t bytes = 0;                 ///< both layers' blocks
  std::size_t dense_bytes = 0;           ///< the dense path's matrix: 8 n^2
  std::size_t preconditioner_bytes = 0;  ///< its blocks' LU factors
  int max_rank = 0;
  double mean_rank = 0.0;
  double compress_s = 0.0, precondition_s = 0.0, solve_s = 0.0;
};

/// Checks the options; throws InputError naming the option and the rule.
void CheckCompressOptions(const CompressOptions& options);

/// The system of one mesh, compressed: its product, right-hand side and preconditioner. It keeps
/// a reference to `mesh`, which must outlive it.
class CompressedSystem {
 public:
  CompressedSystem(const Mesh& mesh, const SolveOptions& options, const CompressOptions& compress);
  ~CompressedSystem();

  const Layout& layout() const;
  const Eigen::VectorXd& rhs() const;
  /// y = A x, A the matrix SolveDense assembles (to the compression's tolerance).
  void Apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  /// v <- M^-1 v.
  void Precondition(Eigen::VectorXd& v) const;
  /// The layers (InternalError when a layer has no column: no triangle carries its density).
  const hmatrix::HMatrix& single_layer() const;
  const hmatrix::HMatrix& double_layer() const;  ///< with the jump 1/2 on the diagonal

  /// GMRES from `guess` (zero when empty). Throws InputError when it does not converge in
  /// gmres_max_iterations.
  Eigen::VectorXd Solve(const Eigen::VectorXd& guess, CompressedStats* stats) const;
  /// The statistics of the compression and the preconditioner (no solve).
  CompressedStats Stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The compressed counterpart of SolveDense.
Solution SolveCompressed(const Mesh& mesh, const SolveOptions& options = {},
                         const CompressOptions& compress = {}, CompressedStats* stats = nullptr);

}  // namespace efish::bem3d
