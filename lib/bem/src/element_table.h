// A run of a mesh's elements as arrays (structure of arrays), with what KernelRow computes per
// element and pair (length, unit tangent, length x (ln ell + 1)) computed once per element. Its
// rows give the same bits as KernelRow(..., KernelPath::kAngleSeries): the same operations in
// the same order, only read from the arrays instead of recomputed at every pair. The fast
// step's exact blocks (the robot's own, and its couplings with the near scene) are filled from
// these rows, many times per element and step.
#pragma once

#include <vector>

#include "efish/bem/mesh.h"

namespace efish::bem {

struct ElementTable {
  // Per element k (mesh element e0 + k of Assign): ends, midpoint, unit tangent, length,
  // length * (log_scale + 1), and whether its end b is exactly the next element's end a.
  std::vector<double> ax, ay, bx, by, mx, my, tx, ty, len, len_ls;
  std::vector<char> chained;

  void Assign(const Mesh& mesh, int e0, int e1, double log_scale);
};

/// G and H (without the 1/2 jump) of the table's elements [m0, m1) seen from (x, y); `self` is
/// the table index of the element whose midpoint (x, y) is (its pair gets H = 0 and no angle
/// term), or -1. The same values, to the bit, as KernelRow(kAngleSeries) for that row.
void SeriesRow(const ElementTable& t, double x, double y, int self, int m0, int m1, double* G,
               double* H);

}  // namespace efish::bem
