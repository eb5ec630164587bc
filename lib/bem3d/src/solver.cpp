#include "efish/bem3d/solver.h"

#include <Eigen/LU>
#include <limits>
#include <utility>

#include "efish/bem3d/kernels.h"
#include "efish/core/error.h"
#include "efish/core/parallel.h"
#include "pair_entries.h"

namespace efish::bem3d {

Layout LayoutOf(const Mesh& mesh, const SolveOptions& options) {
  return bem_base::LayoutOf(
      mesh.triangles, mesh.boundaries,
      bem_base::ConstantRule{.bounded = options.conserve,
                             .unbounded = options.infinity == Infinity::kZeroCurrent});
}

namespace {
// add(row, col, v) and rhs(row, v) into the block's entries and right-hand side; rows and columns
// outside it are skipped.
auto WritersOf(Block& block) {
  const auto add = [&block](int row, int col, double v) {
    const int r = row - block.row0, c = col - block.col0;
    if (r >= 0 && r < block.A.rows() && c >= 0 && c < block.A.cols()) block.A(r, c) += v;
  };
  const auto rhs = [&block](int row, double v) {
    const int r = row - block.row0;
    if (r >= 0 && r < block.b.size()) block.b(r) += v;
  };
  return std::pair{add, rhs};
}
}  // namespace

void AddElementPairs(const Mesh& mesh, const Layout& L, const std::vector<Facet>& facets,
                     const SolveOptions& options, int l0, int l1, int m0, int m1, Block& block) {
  const auto [add, rhs] = WritersOf(block);
  // Each row l is written by one thread only (its BIE and, on a transmission body, its inside
  // BIE), so the rows fill in parallel.
  ExceptionCarrier carry;  // an exception must not leave the OpenMP region
#pragma omp parallel for schedule(dynamic, 8)
  for (int l = l0; l < l1; ++l)
    carry.Run([&] {
      const Vec3 x = facets[l].centroid;
      for (int m = m0; m < m1; ++m) {
        const Layers k = TriangleLayers(x, facets[m].p);
        // Flat triangles: no self double layer, the jump 1/2 on the diagonal.
        PairEntries(mesh, L, l, m, k.single, l == m ? 0.0 : k.dbl, l == m ? 0.5 : 0.0, add, rhs);
      }
      if (options.incident && m0 == 0) rhs(L.primary[l], options.incident(x));  // once per row
    });
  carry.Rethrow();
}

void AddGlobalEntries(const Mesh& mesh, const Layout& L, const std::vector<Facet>& facets, int l0,
                      int l1, int m0, int m1, Block& block) {
  const auto [add, rhs] = WritersOf(block);
  GlobalEntries(mesh, L, facets, l0, l1, m0, m1, add, rhs);
}

std::vector<Facet> FacetsOf(const Mesh& mesh) {
  std::vector<Facet> facets(mesh.size());
  for (int m = 0; m < mesh.size(); ++m) facets[m] = mesh.FacetOf(m);
  return facets;
}

Solution Unpack(const Mesh& mesh, const Layout& L, const Eigen::VectorXd& sol) {
  if (!sol.allFinite()) throw InternalError("3-D BEM solve produced non-finite values");
  const int n = mesh.size();
  Solution s;
  s.phi.resize(n);
  s.q.resize(n);
  s.floating_potential.assign(mesh.boundaries.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t bi = 0; bi < mesh.boundaries.size(); ++bi)
    if (L.floating[bi] >= 0) s.floating_potential[bi] = sol(L.floating[bi]);
  for (int m = 0; m < n; ++m) {
    const Triangle& t = mesh.triangles[m];
    const Boundary& bm = mesh.boundaries[t.boundary];
    const double u = sol(L.primary[m]);
    switch (bm.kind) {
      case BoundaryKind::kMixed:
        s.phi(m) = t.bc.type == Bc::kDirichlet ? t.bc.value : u;
        s.q(m) = t.bc.type == Bc::kDirichlet ? u : t.bc.value;
        break;
      case BoundaryKind::kFloating:
        s.phi(m) = s.floating_potential[t.boundary];
        s.q(m) = u;
        break;
      case BoundaryKind::kTransmission:
        s.phi(m) = u;
        s.q(m) = sol(L.transmission[m]);
        break;
    }
  }
  s.constant = L.constant >= 0 ? sol(L.constant) : 0.0;
  return s;
}

Solution SolveDense(const Mesh& mesh, const SolveOptions& options) {
  if (mesh.triangles.empty()) throw InputError("the 3-D BEM mesh is empty");
  if (options.incident && mesh.Bounded())
    throw InputError("an incident field is only meaningful in unbounded water");
  const Layout L = LayoutOf(mesh, options);
  const int n = mesh.size();
  const std::vector<Facet> facets = FacetsOf(mesh);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(L.size, L.size);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(L.size);
  Block block{A, b, 0, 0};
  AddElementPairs(mesh, L, facets, options, 0, n, 0, n, block);
  AddGlobalEntries(mesh, L, facets, 0, n, 0, n, block);
  return Unpack(mesh, L, A.partialPivLu().solve(b));
}

std::vector<double> ElectrodeCurrents(const Mesh& mesh, const Solution& s, double conductivity) {
  std::vector<double> I(mesh.ElectrodeCount(), 0.0);
  for (int m = 0; m < mesh.size(); ++m) {
    const int id = mesh.triangles[m].bc.electrode;
    if (id >= 0) I[id] -= conductivity * s.q(m) * mesh.FacetOf(m).area;
  }
  return I;
}

double ConservationResidual(const Mesh& mesh, const Solution& s, double conductivity) {
  double sum = 0.0;
  for (int m = 0; m < mesh.size(); ++m) sum += s.q(m) * mesh.FacetOf(m).area;
  return -conductivity * sum;
}

double BoundaryCurrent(const Mesh& mesh, const Solution& s, double conductivity, int b) {
  const Boundary& bd = mesh.boundaries[b];
  double sum = 0.0;
  for (int m = bd.first; m < bd.first + bd.count; ++m) sum += s.q(m) * mesh.FacetOf(m).area;
  return -conductivity * sum;
}

double PotentialInWater(const Mesh& mesh, const Solution& s, const Vec3& x,
                        const SolveOptions& options) {
  double phi = s.constant + (options.incident ? options.incident(x) : 0.0);
  for (int m = 0; m < mesh.size(); ++m) {
    const Layers k = TriangleLayers(x, mesh.FacetOf(m).p);
    phi += k.single * s.q(m) - k.dbl * s.phi(m);
  }
  return phi;
}

}  // namespace efish::bem3d
