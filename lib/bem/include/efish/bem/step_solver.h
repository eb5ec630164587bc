// Exact reuse across time steps: the scene (tank + fixed objects) is assembled and factored
// once; each step assembles only the blocks that involve the moving robot and solves through a
// Schur complement on the robot's unknowns. Agrees with SolveDense on the combined mesh (same
// kernel scale) to round-off.
//
// The scene block alone is singular when the scene is an insulating (all-Neumann) tank: the
// constant potential is in its null space, and only the robot's electrodes fix it. The solver
// then factors the rank-one modified block A_SS + u v^T (u = v = 1/sqrt(n)) and carries the
// correction as one extra unknown w = v^T x_S in the small system (bordered form, exact).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include "efish/bem/mesh.h"
#include "efish/bem/solver.h"

namespace efish::bem {

class StepSolver {
 public:
  /// `scene`: the fixed boundaries (may be empty: unbounded water with the robot only).
  /// options.log_scale unset = ln(scene diameter) (ln(1 m) for an empty scene).
  explicit StepSolver(Mesh scene, SolveOptions options = {});

  /// Solves scene + robot. The robot mesh may change size from step to step. The returned
  /// solution indexes the combined mesh (combined()): scene elements first, then the robot's.
  Solution Solve(const Mesh& robot);

  const Mesh& combined() const { return combined_; }
  const Mesh& scene() const { return scene_; }
  /// The kernel scale every step uses (pass it to SolveDense to compare).
  double log_scale() const { return log_scale_; }
  int static_unknowns() const { return n_static_; }
  /// The factored scene: (A_SS + u v^T)^-1 when augmented() (an all-Neumann tank), else A_SS^-1;
  /// and the static rows' right-hand side from the scene's own data.
  const Eigen::MatrixXd& scene_inverse() const { return inverse_; }
  const Eigen::VectorXd& static_rhs() const { return b_static_; }
  bool augmented() const { return augmented_; }

 private:
  Mesh scene_, combined_;
  SolveOptions options_;
  double log_scale_ = 0.0;
  int n_static_ = 0;
  bool augmented_ = false;
  Eigen::MatrixXd inverse_;   // (A_SS + u v^T)^-1, n_S x n_S
  Eigen::VectorXd b_static_;  // right-hand side of the static rows from the scene's own data
  // Per-step work space (resized only when the robot's size changes).
  Eigen::MatrixXd B_, C_, D_, W_, S_;
  Eigen::VectorXd bS_, bd_, bd2_;
};

}  // namespace efish::bem
