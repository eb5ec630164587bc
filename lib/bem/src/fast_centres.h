// The fast step's centres (docs/bem.md, "The fast step"): what a centre of the grid keeps of
// the scene, and the centre prepared ahead on a background thread.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <future>
#include <memory>
#include <utility>
#include <vector>

#include "efish/bem/fast_step.h"

namespace efish::bem {

// What a centre keeps: the scene split into near (exact) and far (expanded) elements, and the
// products through the factored scene that do not depend on where the robot is in the disc.
struct FastStepSolver::Centre {
  Vec2 c;
  std::vector<std::pair<int, int>> runs;  // near scene elements, as index ranges
  // Per near element, in the runs' order: its row in Bn (or -1), and how a robot row's pair
  // with it enters Cn and the right-hand side (ScatterPair's rule, its columns through col_map).
  struct NearColumns {
    enum Kind { kDirichlet, kNeumann, kFloating, kTransmission } kind;
    int a = -1, b = -1;  // the columns of -G or H (primary), and of the second unknown
    double value = 0.0;
  };
  std::vector<int> near_elements;  // the near elements themselves
  std::vector<int> near_rows;
  std::vector<NearColumns> near_cols;
  int near = 0;
  std::vector<int> I, J;              // near rows (primary rows), near columns (all they touch)
  std::vector<int> row_map, col_map;  // static index -> position in I / J, else -1
  Eigen::MatrixXd K;                  // Gamma' A^-1 Phi'          (rC' x rB')
  Eigen::VectorXd tb;                 // Gamma' A^-1 b_static       (rC')
  Eigen::VectorXd gamma;   // far scene data into the robot rows, on the robot basis (rC')
  Eigen::MatrixXd V1;      // A^-1 Phi'                  (nS x rB')
  Eigen::MatrixXd T1_I;    // (Gamma' A^-1)(:, I)        (rC' x nI)
  Eigen::MatrixXd V1_J;    // (A^-1 Phi')(J, :)          (nJ x rB')
  Eigen::MatrixXd inv_JI;  // A^-1(J, I)
  Eigen::VectorXd xb_J;    // (A^-1 b_static)(J)
};

// A centre prepared by a background thread: its node, the global rows it is for, the combined
// mesh and layout it reads (copies: the step's change under it), and the thread's result. The
// future is the last member: it is waited for before the copies go.
struct FastStepSolver::Ahead {
  Node node;
  int key = -1;
  Mesh combined;
  Layout layout;
  std::atomic<bool> cancel{false};  // set when the centre is no longer wanted: the thread stops
  std::future<std::unique_ptr<Centre>> centre;
  ~Ahead() {
    cancel = true;
    if (centre.valid()) centre.wait();
  }
};

namespace detail {

// out = A B with B's columns in fixed blocks shared among the assembly team (rows.h), each
// block a serial product (dense.h): a centre's products use both cores and give the same bits on
// any number of threads (the blocks do not depend on it). Once `cancel` is set, the blocks not
// begun are skipped (the product is then incomplete, and dropped by the caller).
void ColumnBlockedProduct(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::MatrixXd& out,
                          const std::atomic<bool>* cancel = nullptr);

// Where the robot is heading: its box centre this many steps on at the last step's pace.
inline constexpr double kStepsAhead = 20.0;

inline int Terms(const FastStepOptions& o) {
  return std::max(1, static_cast<int>(std::ceil(std::log(o.tolerance) / std::log(o.ratio))) - 1);
}

}  // namespace detail
}  // namespace efish::bem
