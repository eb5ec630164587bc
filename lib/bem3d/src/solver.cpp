#include "efish/bem3d/solver.h"

#include <Eigen/LU>
#include <limits>

#include "efish/bem3d/kernels.h"
#include "efish/core/error.h"

namespace efish::bem3d {

namespace {

bool HasDirichlet(const Mesh& mesh) {
  for (const Triangle& t : mesh.triangles) {
    if (mesh.boundaries[t.boundary].kind == BoundaryKind::kMixed && t.bc.type == Bc::kDirichlet)
      return true;
  }
  return false;
}

int OuterBoundary(const Mesh& mesh) {
  for (std::size_t i = 0; i < mesh.boundaries.size(); ++i)
    if (mesh.boundaries[i].outer) return static_cast<int>(i);
  return -1;
}

}  // namespace

Layout3 Layout3::Of(const Mesh& mesh, const SolveOptions3& options) {
  Layout3 L;
  L.primary.assign(mesh.size(), -1);
  L.transmission.assign(mesh.size(), -1);
  L.floating.assign(mesh.boundaries.size(), -1);
  int idx = 0;
  for (std::size_t bi = 0; bi < mesh.boundaries.size(); ++bi) {
    const Boundary& b = mesh.boundaries[bi];
    for (int m = b.first; m < b.first + b.count; ++m) {
      L.primary[m] = idx++;
      if (b.kind == BoundaryKind::kTransmission) L.transmission[m] = idx++;
    }
    if (b.kind == BoundaryKind::kFloating) L.floating[bi] = idx++;
  }
  const bool dirichlet = HasDirichlet(mesh);
  if (mesh.Bounded()) {
    if (!dirichlet) {  // defined up to a constant: gauge it
      L.constant = idx++;
      L.gauge = true;
    } else if (options.conserve) {  // C with the zero-total-current row
      L.constant = idx++;
    }
  } else if (dirichlet && options.infinity == Infinity::kZeroCurrent) {
    L.constant = idx++;  // the potential at infinity, with the zero-total-current row
  }
  L.size = idx;
  return L;
}

void AddElementPairs3(const Mesh& mesh, const Layout3& L, const std::vector<Facet>& facets,
                      const SolveOptions3& options, int l0, int l1, int m0, int m1, Block3& block) {
  const auto in = [&](int row, int col) {
    const int r = row - block.row0, c = col - block.col0;
    return r >= 0 && r < block.A.rows() && c >= 0 && c < block.A.cols();
  };
  const auto add = [&](int row, int col, double v) {
    if (in(row, col)) block.A(row - block.row0, col - block.col0) += v;
  };
  const auto rhs = [&](int row, double v) {
    const int r = row - block.row0;
    if (r >= 0 && r < block.b.size()) block.b(r) += v;
  };
  // Each row l is written by one thread only (its BIE and, on a transmission body, its inside
  // BIE), so the rows fill in parallel.
#pragma omp parallel for schedule(dynamic, 8)
  for (int l = l0; l < l1; ++l) {
    const Vec3 x = facets[l].centroid;
    const int row = L.primary[l], row_in = L.transmission[l];
    for (int m = m0; m < m1; ++m) {
      const Triangle& tm = mesh.triangles[m];
      const Boundary& bm = mesh.boundaries[tm.boundary];
      const Layers3 k = TriangleLayers(x, facets[m].p);
      const double G = k.single;
      const double jump = l == m ? 0.5 : 0.0;
      const double Hk = l == m ? 0.0 : k.dbl;  // flat: no self double layer
      const double H = Hk + jump;
      switch (bm.kind) {
        case BoundaryKind::kMixed:
          if (tm.bc.type == Bc::kDirichlet) {
            add(row, L.primary[m], -G);
            rhs(row, -H * tm.bc.value);
          } else {
            add(row, L.primary[m], H);
            rhs(row, G * tm.bc.value);
          }
          break;
        case BoundaryKind::kFloating:
          add(row, L.primary[m], -G);
          add(row, L.floating[tm.boundary], H);
          break;
        case BoundaryKind::kTransmission:
          add(row, L.primary[m], H);
          add(row, L.transmission[m], -G);
          if (row_in >= 0 && mesh.triangles[l].boundary == tm.boundary) {
            // Inside: 1/2 phi - sum H phi + (gamma / gamma_in) sum G q = 0.
            add(row_in, L.primary[m], jump - Hk);
            add(row_in, L.transmission[m], G / bm.conductivity_ratio);
          }
          break;
      }
    }
    if (options.incident && m0 == 0) rhs(row, options.incident(x));  // once per row
  }
}

void AddGlobalEntries3(const Mesh& mesh, const Layout3& L, const std::vector<Facet>& facets, int l0,
                       int l1, int m0, int m1, Block3& block) {
  const auto add = [&](int row, int col, double v) {
    const int r = row - block.row0, c = col - block.col0;
    if (r >= 0 && r < block.A.rows() && c >= 0 && c < block.A.cols()) block.A(r, c) += v;
  };
  const auto rhs = [&](int row, double v) {
    const int r = row - block.row0;
    if (r >= 0 && r < block.b.size()) block.b(r) += v;
  };
  const int c = L.constant;
  if (c >= 0)
    for (int l = l0; l < l1; ++l) add(L.primary[l], c, -1.0);
  // The rows that are not BIEs: zero net current of each floating body, and C's row.
  const int outer = OuterBoundary(mesh);
  for (int m = m0; m < m1; ++m) {
    const Triangle& tm = mesh.triangles[m];
    const Boundary& bm = mesh.boundaries[tm.boundary];
    const double area = facets[m].area;
    if (bm.kind == BoundaryKind::kFloating) add(L.floating[tm.boundary], L.primary[m], area);
    if (c < 0) continue;
    if (L.gauge) {
      if (tm.boundary == outer) add(c, L.primary[m], area);  // mean phi on the tank = 0
      continue;
    }
    switch (bm.kind) {  // zero total current
      case BoundaryKind::kMixed:
        if (tm.bc.type == Bc::kDirichlet) {
          add(c, L.primary[m], area);
        } else {
          rhs(c, -area * tm.bc.value);
        }
        break;
      case BoundaryKind::kFloating:
        add(c, L.primary[m], area);
        break;
      case BoundaryKind::kTransmission:
        add(c, L.transmission[m], area);
        break;
    }
  }
}

std::vector<Facet> FacetsOf(const Mesh& mesh) {
  std::vector<Facet> facets(mesh.size());
  for (int m = 0; m < mesh.size(); ++m) facets[m] = mesh.FacetOf(m);
  return facets;
}

Solution3 Unpack(const Mesh& mesh, const Layout3& L, const Eigen::VectorXd& sol) {
  if (!sol.allFinite()) throw InternalError("3-D BEM solve produced non-finite values");
  const int n = mesh.size();
  Solution3 s;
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

Solution3 SolveDense(const Mesh& mesh, const SolveOptions3& options) {
  if (mesh.triangles.empty()) throw InputError("the 3-D BEM mesh is empty");
  if (options.incident && mesh.Bounded())
    throw InputError("an incident field is only meaningful in unbounded water");
  const Layout3 L = Layout3::Of(mesh, options);
  const int n = mesh.size();
  const std::vector<Facet> facets = FacetsOf(mesh);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(L.size, L.size);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(L.size);
  Block3 block{A, b, 0, 0};
  AddElementPairs3(mesh, L, facets, options, 0, n, 0, n, block);
  AddGlobalEntries3(mesh, L, facets, 0, n, 0, n, block);
  return Unpack(mesh, L, A.partialPivLu().solve(b));
}

std::vector<double> ElectrodeCurrents(const Mesh& mesh, const Solution3& s, double conductivity) {
  std::vector<double> I(mesh.ElectrodeCount(), 0.0);
  for (int m = 0; m < mesh.size(); ++m) {
    const int id = mesh.triangles[m].bc.electrode;
    if (id >= 0) I[id] -= conductivity * s.q(m) * mesh.FacetOf(m).area;
  }
  return I;
}

double ConservationResidual(const Mesh& mesh, const Solution3& s, double conductivity) {
  double sum = 0.0;
  for (int m = 0; m < mesh.size(); ++m) sum += s.q(m) * mesh.FacetOf(m).area;
  return -conductivity * sum;
}

double BoundaryCurrent(const Mesh& mesh, const Solution3& s, double conductivity, int b) {
  const Boundary& bd = mesh.boundaries[b];
  double sum = 0.0;
  for (int m = bd.first; m < bd.first + bd.count; ++m) sum += s.q(m) * mesh.FacetOf(m).area;
  return -conductivity * sum;
}

double PotentialInWater(const Mesh& mesh, const Solution3& s, const Vec3& x,
                        const SolveOptions3& options) {
  double phi = s.constant + (options.incident ? options.incident(x) : 0.0);
  for (int m = 0; m < mesh.size(); ++m) {
    const Layers3 k = TriangleLayers(x, mesh.FacetOf(m).p);
    phi += k.single * s.q(m) - k.dbl * s.phi(m);
  }
  return phi;
}

}  // namespace efish::bem3d
