// What a fast step reuses of the steps before it (docs/bem.md, "The fast step"): the robot's
// own kernel values of the element pairs that moved rigidly with one part, and the unknowns of
// the last steps' robot elements for GMRES's start.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "efish/bem/fast_step.h"
#include "element_table.h"

namespace efish::bem {

// A step's robot unknowns as the next steps need them: per robot element its key, half
// length, boundary condition and unknown; and what was kept of that step (its solution, and the
// LU factors of its system when they were formed).
struct StepRecord {
  // Per robot element: its key's part and local midpoint, its boundary condition's type and
  // electrode as one number, and its half length (arrays, for PairUnknowns's search).
  std::vector<int> part;
  std::vector<double> lx, ly;
  std::vector<std::int64_t> kind;
  std::vector<double> half;
  std::vector<int> unknown;  // robot-local unknown of each robot element
  int constant = -1;         // robot-local unknown of C, or -1
  int size = 0;              // robot-local unknowns (with the augmentation row)
  Eigen::VectorXd y;         // the step's robot-local solution
  Eigen::MatrixXf inverse;   // its system's inverse, in single precision (the preconditioner)
};

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The robot's own kernel values (KernelRow's, without the jump) at a step, for the next step:
// per robot element its key, and G, H over (collocation element, source element), in the
// top-left n x n of matrices that only grow. Two buffers, swapped at each step, so that a step
// allocates nothing once they have grown.
struct SelfKernels {
  struct Entry {
    std::vector<BodyKey> keys;
    RowMatrix G, H;
  };
  Entry last, next;
  bool has_last = false;
  ElementTable table;  // this step's robot elements
  // Per robot element: its unknown's column in the block, its condition and datum.
  std::vector<int> col;
  std::vector<char> dirichlet;
  std::vector<double> value;
  std::vector<int> kept_part;  // AddRobotSelf's, per element
  // A row's columns as runs: [m0, m1) computed (src < 0), or copied from the last step's
  // columns src, src + 1, ... Per part, for its rows that are kept (`parts` holds the parts,
  // `runs` their runs, in the same order), and for the rows that are not (`fresh`).
  struct Run {
    int m0, m1, src;
  };
  std::vector<int> parts;
  std::vector<std::vector<Run>> runs;
  std::vector<Run> fresh;
  std::vector<const std::vector<Run>*> row_runs;  // per row: its part's runs, or fresh
  std::vector<std::uint64_t> take_g;  // all ones where dirichlet (the column takes -G), else 0
  std::vector<int> with_data;         // the elements whose datum is not zero
};

namespace detail {

// One row's pairs with the robot's elements (kernel values G, H without the jump; `self`: the
// robot element whose row it is, or -1) into the row's entries of the robot's columns (a
// contiguous row `out`, the robot's columns consecutive from rc.col[0]: AddRobotSelf checks
// it), as ScatterRow puts them for a mixed boundary: -G or H + jump in the column, the datum's
// term added to `rhs` in column order. Returns the row's right-hand side. The data's terms are
// added only for the elements with a nonzero datum: a term G * 0 is a zero, and adding a zero
// to a sum that started at +0 leaves its bits as they are. With `assign`, the entries are
// written as 0 + value (the bits of a value added to a zeroed entry) over whatever was there.
double ScatterOnRobotColumns(const SelfKernels& rc, const double* G, const double* H, int self,
                             double* out, double rhs, bool assign = false);

// The robot's own block [e0, e1)^2 into `blk`, which holds the block's transpose (so that each
// row is written into a contiguous column): a pair of elements that are both the last
// step's elements moved rigidly with one part keeps the last step's kernel values; the others
// are computed (SeriesRow on the runs of columns between kept ones, which gives the values a
// whole row would). The values used are left in self.next for the next step. The block's
// entries of the pairs are written, not added (their earlier values are not read: the caller
// need not zero them).
void AddRobotSelf(const Mesh& mesh, const Layout& layout, double ls, int e0, int e1,
                  std::span<const BodyKey> keys, SelfKernels& self, Block& blk,
                  FastStepStats& stats);

// The unknowns of this step's robot system paired with those of `f`: out[i] is the earlier
// unknown of this step's unknown i, or -1. Elements are paired by BodyKey (same part, same
// boundary condition, midpoints within half an element), each earlier one at most once; the
// search runs along the outline from the previous pair, as both meshes follow it in order.
std::vector<int> PairUnknowns(const StepRecord& f, const StepRecord& now, int size, bool aug);

// The unknowns of the elements without an earlier value in y (guess[unknown] < 0: elements new
// near the joints) start from the mean of the nearest elements before and after them along the
// outline (within 8) that have one and the same part and condition, or the one of the two there
// is. (From zero, their residual was ~96 % of the first one's in the default run, and the
// iterations 8.3 a step instead of 8.0.)
void FillFromNeighbours(const StepRecord& now, const std::vector<int>& guess, Eigen::VectorXd& y);

// This step's robot elements as a StepRecord (without its solution): built once a step, paired
// with the earlier records and then kept.
StepRecord Record(const Mesh& combined, const Layout& layout, int e0, int e1, int nS, int size,
                  std::span<const BodyKey> keys);

}  // namespace detail
}  // namespace efish::bem
