// The moving-robot solver of the 3-D BEM, as in 2-D (efish/bem/step_solver.h): the scene (tank,
// fixed objects) is assembled and factored once; each step assembles only the blocks that
// involve the robot and solves a Schur complement on the robot's unknowns (and the global ones).
// The scene block alone is singular for an all-insulating tank (constants are in its null space);
// the solver factors the rank-one modified block A_SS + u v^T (u = v = 1 / sqrt(n_S)) and carries
// w = v^T x_S as one more unknown of the small system (bordered form, exact). Agrees with
// SolveDense on the combined mesh to round-off.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include "efish/bem3d/solver.h"

namespace efish::bem3d {

class StepSolver {
 public:
  /// `scene`: the fixed boundaries (may be empty: unbounded water with the robot only).
  explicit StepSolver(Mesh scene, SolveOptions options = {});

  /// Solves scene + robot; the solution indexes combined(): the scene's triangles first.
  Solution Solve(const Mesh& robot);

  const Mesh& combined() const { return combined_; }
  int static_unknowns() const { return n_static_; }

 private:
  Mesh scene_, combined_;
  SolveOptions options_;
  std::vector<Facet> scene_facets_;
  int n_static_ = 0;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;  // of A_SS + u v^T
  Eigen::VectorXd b_static_;                 // the static rows' right-hand side from the scene
  Eigen::VectorXd Minv_u_;                   // (A_SS + u v^T)^-1 u
};

}  // namespace efish::bem3d
