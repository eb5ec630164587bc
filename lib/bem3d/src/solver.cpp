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

Solution3 SolveDense(const Mesh& mesh, const SolveOptions3& options) {
  if (mesh.triangles.empty()) throw InputError("the 3-D BEM mesh is empty");
  if (options.incident && mesh.Bounded())
    throw InputError("an incident field is only meaningful in unbounded water");
  const Layout3 L = Layout3::Of(mesh, options);
  const int n = mesh.size();
  std::vector<Facet> facets(n);
  for (int m = 0; m < n; ++m) facets[m] = mesh.FacetOf(m);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(L.size, L.size);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(L.size);
  // Rows: each row l is written by one thread only (its BIE and, on a transmission body, its
  // inside BIE), so the rows fill in parallel.
#pragma omp parallel for schedule(dynamic, 8)
  for (int l = 0; l < n; ++l) {
    const Vec3 x = facets[l].centroid;
    const int row = L.primary[l], row_in = L.transmission[l];
    for (int m = 0; m < n; ++m) {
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
            A(row, L.primary[m]) -= G;
            b(row) -= H * tm.bc.value;
          } else {
            A(row, L.primary[m]) += H;
            b(row) += G * tm.bc.value;
          }
          break;
        case BoundaryKind::kFloating:
          A(row, L.primary[m]) -= G;
          A(row, L.floating[tm.boundary]) += H;
          break;
        case BoundaryKind::kTransmission:
          A(row, L.primary[m]) += H;
          A(row, L.transmission[m]) -= G;
          if (row_in >= 0 && mesh.triangles[l].boundary == tm.boundary) {
            // Inside: 1/2 phi - sum H phi + (gamma / gamma_in) sum G q = 0.
            A(row_in, L.primary[m]) += jump - Hk;
            A(row_in, L.transmission[m]) += G / bm.conductivity_ratio;
          }
          break;
      }
    }
    if (L.constant >= 0) A(row, L.constant) -= 1.0;
    if (options.incident) b(row) += options.incident(x);
  }
  // The rows that are not BIEs: zero net current of each floating body, and C's row.
  const int outer = OuterBoundary(mesh);
  for (int m = 0; m < n; ++m) {
    const Triangle& tm = mesh.triangles[m];
    const Boundary& bm = mesh.boundaries[tm.boundary];
    const double area = facets[m].area;
    if (bm.kind == BoundaryKind::kFloating) A(L.floating[tm.boundary], L.primary[m]) += area;
    if (L.constant < 0) continue;
    const int c = L.constant;
    if (L.gauge) {
      if (tm.boundary == outer) A(c, L.primary[m]) += area;  // mean phi on the tank = 0
      continue;
    }
    switch (bm.kind) {  // zero total current
      case BoundaryKind::kMixed:
        if (tm.bc.type == Bc::kDirichlet) {
          A(c, L.primary[m]) += area;
        } else {
          b(c) -= area * tm.bc.value;
        }
        break;
      case BoundaryKind::kFloating:
        A(c, L.primary[m]) += area;
        break;
      case BoundaryKind::kTransmission:
        A(c, L.transmission[m]) += area;
        break;
    }
  }
  const Eigen::VectorXd sol = A.partialPivLu().solve(b);
  if (!sol.allFinite()) throw InternalError("3-D BEM solve produced non-finite values");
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
