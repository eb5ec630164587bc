#include "efish/bem3d/compressed.h"

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <exception>
#include <sstream>

#include "efish/bem3d/kernels.h"
#include "efish/core/error.h"
#include "efish/core/gmres.h"
#include "pair_entries.h"

namespace efish::bem3d {

namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// One layer of the column triangles `cols[j]` at the row triangles' centroids: the single layer,
// or the double layer with its jump 1/2 on the diagonal.
class LayerEntries final : public hmatrix::Entries {
 public:
  LayerEntries(const std::vector<Facet>& facets, const std::vector<int>& cols, bool dbl)
      : facets_(facets), cols_(cols), dbl_(dbl) {}
  int Count() const override { return 1; }
  void Fill(std::span<const int> rows, std::span<const int> cols,
            std::span<Eigen::MatrixXd* const> out) const override {
    Eigen::MatrixXd& A = *out[0];
    for (std::size_t b = 0; b < cols.size(); ++b) {
      const int m = cols_[cols[b]];
      for (std::size_t a = 0; a < rows.size(); ++a) {
        const int l = rows[a];
        const Vec3& x = facets_[l].centroid;
        A(a, b) = dbl_ ? (l == m ? 0.5 : TriangleDoubleLayer(x, facets_[m].p))
                       : TriangleLayers(x, facets_[m].p).single;
      }
    }
  }

 private:
  const std::vector<Facet>& facets_;
  const std::vector<int>& cols_;
  bool dbl_;
};

// A cluster tree of the triangles `which` (numbered 0.. in that list).
std::shared_ptr<const hmatrix::ClusterTree> TreeOf(const std::vector<Facet>& facets,
                                                   const std::vector<int>& which, int leaf_size) {
  std::vector<Vec3> points(which.size());
  std::vector<hmatrix::Box> extents(which.size());
  for (std::size_t k = 0; k < which.size(); ++k) {
    points[k] = facets[which[k]].centroid;
    for (const Vec3& p : facets[which[k]].p) extents[k].Add(p);
  }
  return std::make_shared<const hmatrix::ClusterTree>(
      hmatrix::ClusterTree::Build(points, extents, leaf_size));
}

}  // namespace

void CheckCompressOptions(const CompressOptions3& c) {
  const auto fail = [](const std::string& what) {
    throw InputError("3-D compressed solve: " + what);
  };
  if (!(c.hmatrix.tolerance > 0.0 && c.hmatrix.tolerance < 1.0))
    fail("tolerance must lie in (0, 1)");
  if (!(c.hmatrix.admissibility > 0.0)) fail("admissibility must be positive");
  if (c.hmatrix.leaf_size < 1) fail("leaf_size must be at least 1");
  if (c.precondition_size < c.hmatrix.leaf_size)
    fail("precondition_size must be at least leaf_size");
  if (!(c.gmres_tolerance > 0.0 && c.gmres_tolerance < 1.0))
    fail("gmres_tolerance must lie in (0, 1)");
  if (c.gmres_restart < 1 || c.gmres_max_iterations < 1)
    fail("gmres_restart and gmres_max_iterations must be at least 1");
}

struct CompressedSystem3::Impl {
  const Mesh& mesh;
  SolveOptions3 options;
  CompressOptions3 compress;
  Layout3 L;
  std::vector<Facet> facets;
  std::shared_ptr<const hmatrix::ClusterTree> tree;  // all triangles: the rows
  // The layers' columns: only the triangles with a density that is unknown or not zero (on the
  // insulating walls q is known and zero, so G has no column there).
  std::vector<int> q_cols, phi_cols;
  std::unique_ptr<hmatrix::HMatrix> G, H;
  Eigen::VectorXd b;
  // Where each triangle's phi and q come from in the unknowns (-1: known, or none).
  std::vector<int> phi_of, q_of;
  // The transmission bodies' boundaries.
  std::vector<int> transmission_bodies;
  struct Entry {
    int row, col;
    double value;
  };
  std::vector<Entry> global_rows;
  // The preconditioner: per cluster its unknowns, the LU of its block and B^-1 E; the global
  // unknowns (floating potentials, C) bordered through their Schur complement.
  struct Cluster {
    std::vector<int> unknowns;
    Eigen::PartialPivLU<Eigen::MatrixXd> lu;
    Eigen::MatrixXd W;  // B^-1 E
  };
  std::vector<Cluster> clusters;
  std::vector<int> globals;  // the global unknowns
  Eigen::MatrixXd F;         // the global rows over every unknown
  Eigen::PartialPivLU<Eigen::MatrixXd> schur;
  CompressedStats3 stats;

  Impl(const Mesh& m, const SolveOptions3& o, const CompressOptions3& c)
      : mesh(m), options(o), compress(c) {}

  // H phi and G q for the triangles' phi and q (zero where a layer has no column).
  void Layers(const Eigen::VectorXd& phi, const Eigen::VectorXd& q, Eigen::VectorXd& Hphi,
              Eigen::VectorXd& Gq) const {
    Eigen::VectorXd ps(phi_cols.size()), qs(q_cols.size());
    for (std::size_t k = 0; k < phi_cols.size(); ++k) ps(k) = phi(phi_cols[k]);
    for (std::size_t k = 0; k < q_cols.size(); ++k) qs(k) = q(q_cols[k]);
    H->Apply(ps, Hphi);
    G->Apply(qs, Gq);
  }

  void Build();
  void BuildPreconditioner();
};

void CompressedSystem3::Impl::Build() {
  const int n = mesh.size();
  facets = FacetsOf(mesh);
  L = Layout3::Of(mesh, options);
  phi_of.assign(n, -1);
  q_of.assign(n, -1);
  Eigen::VectorXd phi_known = Eigen::VectorXd::Zero(n), q_known = Eigen::VectorXd::Zero(n);
  for (int m = 0; m < n; ++m) {
    const Triangle& t = mesh.triangles[m];
    switch (mesh.boundaries[t.boundary].kind) {
      case BoundaryKind::kMixed:
        if (t.bc.type == Bc::kDirichlet) {
          q_of[m] = L.primary[m];
          phi_known(m) = t.bc.value;
        } else {
          phi_of[m] = L.primary[m];
          q_known(m) = t.bc.value;
        }
        break;
      case BoundaryKind::kFloating:
        q_of[m] = L.primary[m];
        phi_of[m] = L.floating[t.boundary];
        break;
      case BoundaryKind::kTransmission:
        phi_of[m] = L.primary[m];
        q_of[m] = L.transmission[m];
        break;
    }
    if (q_of[m] >= 0 || q_known(m) != 0.0) q_cols.push_back(m);
    if (phi_of[m] >= 0 || phi_known(m) != 0.0) phi_cols.push_back(m);
  }
  auto t0 = std::chrono::steady_clock::now();
  std::vector<int> all(n);
  for (int m = 0; m < n; ++m) all[m] = m;
  const int leaf = compress.hmatrix.leaf_size;
  tree = TreeOf(facets, all, leaf);
  G = std::make_unique<hmatrix::HMatrix>(
      std::move(hmatrix::Compress(tree, TreeOf(facets, q_cols, leaf),
                                  LayerEntries(facets, q_cols, false), compress.hmatrix)[0]));
  H = std::make_unique<hmatrix::HMatrix>(
      std::move(hmatrix::Compress(tree, TreeOf(facets, phi_cols, leaf),
                                  LayerEntries(facets, phi_cols, true), compress.hmatrix)[0]));
  stats.compress_s = Seconds(t0);

  for (std::size_t bi = 0; bi < mesh.boundaries.size(); ++bi)
    if (mesh.boundaries[bi].kind == BoundaryKind::kTransmission)
      transmission_bodies.push_back(static_cast<int>(bi));
  // b = phi_inc - H phi_known + G q_known on the BIE rows, C's row from the Neumann data.
  Eigen::VectorXd Hphi, Gq;
  Layers(phi_known, q_known, Hphi, Gq);
  b = Eigen::VectorXd::Zero(L.size);
  for (int l = 0; l < n; ++l) {
    b(L.primary[l]) = Gq(l) - Hphi(l);
    if (options.incident) b(L.primary[l]) += options.incident(facets[l].centroid);
  }
  // The rows that are not BIEs (the floating bodies', C's): kept as entries (l0 = l1 leaves C's
  // column out: Apply adds it), their right-hand side into b.
  const auto keep = [&](int row, int col, double v) { global_rows.push_back({row, col, v}); };
  const auto rhs = [&](int row, double v) { b(row) += v; };
  GlobalEntries(mesh, L, facets, 0, 0, 0, n, keep, rhs);

  t0 = std::chrono::steady_clock::now();
  BuildPreconditioner();
  stats.precondition_s = Seconds(t0);
  stats.triangles = n;
  stats.unknowns = L.size;
  stats.bytes = G->Bytes() + H->Bytes();
  stats.dense_bytes = sizeof(double) * static_cast<std::size_t>(L.size) * L.size;
  stats.max_rank = std::max(G->MaxRank(), H->MaxRank());
  stats.mean_rank = 0.5 * (G->MeanRank() + H->MeanRank());
}

void CompressedSystem3::Impl::BuildPreconditioner() {
  const int n = mesh.size();
  // Clusters: the largest tree nodes of at most precondition_size triangles.
  std::vector<int> node_of_cluster;
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int id = stack.back();
    stack.pop_back();
    const hmatrix::ClusterTree::Node& node = tree->nodes[id];
    if (node.size() <= compress.precondition_size || node.Leaf()) {
      node_of_cluster.push_back(id);
    } else {
      stack.push_back(node.right);
      stack.push_back(node.left);
    }
  }
  const int nc = static_cast<int>(node_of_cluster.size());
  std::vector<int> cluster_of_position(n);
  for (int c = 0; c < nc; ++c) {
    const auto& node = tree->nodes[node_of_cluster[c]];
    for (int k = node.begin; k < node.end; ++k) cluster_of_position[k] = c;
  }
  // Each unknown: its cluster and place there, or its place among the globals.
  std::vector<int> cluster_of(L.size, -1), local(L.size, -1), global(L.size, -1);
  clusters.assign(nc, {});
  for (int c = 0; c < nc; ++c) {
    const auto& node = tree->nodes[node_of_cluster[c]];
    for (int k = node.begin; k < node.end; ++k) {
      const int m = tree->order[k];
      for (int u : {L.primary[m], L.transmission[m]}) {
        if (u < 0) continue;
        cluster_of[u] = c;
        local[u] = static_cast<int>(clusters[c].unknowns.size());
        clusters[c].unknowns.push_back(u);
      }
    }
  }
  for (int u = 0; u < L.size; ++u)
    if (cluster_of[u] < 0) {
      global[u] = static_cast<int>(globals.size());
      globals.push_back(u);
    }
  const int ng = static_cast<int>(globals.size());
  std::vector<Eigen::MatrixXd> B(nc), E(nc);
  for (int c = 0; c < nc; ++c) {
    const int k = static_cast<int>(clusters[c].unknowns.size());
    B[c] = Eigen::MatrixXd::Zero(k, k);
    E[c] = Eigen::MatrixXd::Zero(k, ng);
  }
  F = Eigen::MatrixXd::Zero(ng, L.size);
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(ng, ng);
  // The entries: rows of a cluster over its own unknowns (B) or the globals (E); the global rows
  // over everything (F, Z). Couplings between clusters are left out.
  const auto add = [&](int row, int col, double v) {
    if (global[row] >= 0) {
      if (global[col] >= 0) {
        Z(global[row], global[col]) += v;
      } else {
        F(global[row], col) += v;
      }
      return;
    }
    const int c = cluster_of[row];
    if (global[col] >= 0) {
      E[c](local[row], global[col]) += v;
    } else if (cluster_of[col] == c) {
      B[c](local[row], local[col]) += v;
    }
  };
  const auto no_rhs = [](int, double) {};
  // Each layer's blocks whose rows lie in one cluster, by cluster (a block above the clusters
  // couples different clusters only, or is left out of the preconditioner).
  const auto by_cluster = [&](const hmatrix::HMatrix& h) {
    std::vector<std::vector<int>> of(nc);
    for (int k = 0; k < static_cast<int>(h.blocks().size()); ++k) {
      const hmatrix::BlockIndex& ix = h.blocks()[k].index;
      const int c = cluster_of_position[ix.row0];
      if (cluster_of_position[ix.row0 + ix.rows - 1] == c) of[c].push_back(k);
    }
    return of;
  };
  const std::vector<std::vector<int>> g_blocks = by_cluster(*G), h_blocks = by_cluster(*H);
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic, 1)
  for (int c = 0; c < nc; ++c) {
    try {
      const auto& node = tree->nodes[node_of_cluster[c]];
      const int t0 = node.begin, nt = node.size();
      // The layers between the cluster's own triangles (by tree position): where a layer has no
      // column, its entry is never used (it would multiply known zero data).
      Eigen::MatrixXd Gc = Eigen::MatrixXd::Zero(nt, nt), Hc = Eigen::MatrixXd::Zero(nt, nt);
      const auto gather = [&](const hmatrix::HMatrix& h, const std::vector<int>& cols,
                              const std::vector<int>& blocks, Eigen::MatrixXd& out) {
        const hmatrix::ClusterTree& ct = h.col_tree();
        for (int k : blocks) {
          const hmatrix::Block& blk = h.blocks()[k];
          const hmatrix::BlockIndex& ix = blk.index;
          for (int j = 0; j < ix.cols; ++j) {
            const int pm = tree->position[cols[ct.order[ix.col0 + j]]] - t0;
            if (pm < 0 || pm >= nt) continue;
            for (int i = 0; i < ix.rows; ++i)
              out(ix.row0 - t0 + i, pm) =
                  blk.low_rank ? blk.U.row(i).dot(blk.V.row(j)) : blk.dense(i, j);
          }
        }
      };
      gather(*G, q_cols, g_blocks[c], Gc);
      gather(*H, phi_cols, h_blocks[c], Hc);
      // Rows of this cluster whose columns are global (E, from floating bodies) are written by
      // this cluster's thread only; the global rows (F, Z) are not written here.
      const auto add_local = [&](int row, int col, double v) {
        if (global[row] >= 0) return;
        add(row, col, v);
      };
      for (int j = 0; j < nt; ++j) {
        const int m = tree->order[t0 + j];
        for (int i = 0; i < nt; ++i) {
          const int l = tree->order[t0 + i];
          const double jump = l == m ? 0.5 : 0.0;
          PairEntries(mesh, L, l, m, Gc(i, j), Hc(i, j) - jump, jump, add_local, no_rhs);
        }
      }
    } catch (...) {
#pragma omp critical(efish_bem3d_precondition_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  GlobalEntries(mesh, L, facets, 0, n, 0, n, add, no_rhs);
  // Factor each block, W = B^-1 E, and the Schur complement of the globals.
  std::size_t bytes = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : bytes)
  for (int c = 0; c < nc; ++c) {
    clusters[c].lu.compute(B[c]);
    if (ng > 0) clusters[c].W = clusters[c].lu.solve(E[c]);
    bytes += sizeof(double) * (B[c].size() + clusters[c].W.size());
    B[c] = Eigen::MatrixXd();  // its LU holds a copy
    E[c] = Eigen::MatrixXd();
  }
  if (ng > 0) {
    for (int c = 0; c < nc; ++c) {
      const Cluster& cl = clusters[c];
      for (std::size_t a = 0; a < cl.unknowns.size(); ++a)
        Z.noalias() -= F.col(cl.unknowns[a]) * cl.W.row(static_cast<int>(a));
    }
    schur.compute(Z);
  }
  stats.preconditioner_bytes = bytes;
}

CompressedSystem3::CompressedSystem3(const Mesh& mesh, const SolveOptions3& options,
                                     const CompressOptions3& compress)
    : impl_(std::make_unique<Impl>(mesh, options, compress)) {
  CheckCompressOptions(compress);
  if (mesh.triangles.empty()) throw InputError("the 3-D BEM mesh is empty");
  if (options.incident && mesh.Bounded())
    throw InputError("an incident field is only meaningful in unbounded water");
  impl_->Build();
}

CompressedSystem3::~CompressedSystem3() = default;

const Layout3& CompressedSystem3::layout() const {
  return impl_->L;
}
const Eigen::VectorXd& CompressedSystem3::rhs() const {
  return impl_->b;
}
const hmatrix::HMatrix& CompressedSystem3::single_layer() const {
  return *impl_->G;
}
const hmatrix::HMatrix& CompressedSystem3::double_layer() const {
  return *impl_->H;
}
CompressedStats3 CompressedSystem3::Stats() const {
  return impl_->stats;
}

void CompressedSystem3::Apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  const Impl& s = *impl_;
  const Layout3& L = s.L;
  const int n = s.mesh.size();
  Eigen::VectorXd phi(n), q(n), Hphi, Gq;
  for (int m = 0; m < n; ++m) {
    phi(m) = s.phi_of[m] >= 0 ? x(s.phi_of[m]) : 0.0;
    q(m) = s.q_of[m] >= 0 ? x(s.q_of[m]) : 0.0;
  }
  s.Layers(phi, q, Hphi, Gq);
  y = Eigen::VectorXd::Zero(L.size);
  const double C = L.constant >= 0 ? x(L.constant) : 0.0;
  for (int l = 0; l < n; ++l) y(L.primary[l]) = Hphi(l) - Gq(l) - C;
  // Each transmission body's inside BIE over its own triangles:
  // 1/2 phi_l - sum_{m != l} H_lm phi_m + (1 / ratio) sum G_lm q_m = phi_l - (H phi)_l + ...
  for (int bi : s.transmission_bodies) {
    const Boundary& body = s.mesh.boundaries[bi];
    Eigen::VectorXd pb = Eigen::VectorXd::Zero(n), qb = Eigen::VectorXd::Zero(n);
    for (int m = body.first; m < body.first + body.count; ++m) {
      pb(m) = phi(m);
      qb(m) = q(m);
    }
    s.Layers(pb, qb, Hphi, Gq);
    for (int l = body.first; l < body.first + body.count; ++l)
      y(L.transmission[l]) = phi(l) - Hphi(l) + Gq(l) / body.conductivity_ratio;
  }
  for (const Impl::Entry& e : s.global_rows) y(e.row) += e.value * x(e.col);
}

void CompressedSystem3::Precondition(Eigen::VectorXd& v) const {
  const Impl& s = *impl_;
  const int nc = static_cast<int>(s.clusters.size());
  const int ng = static_cast<int>(s.globals.size());
  std::vector<Eigen::VectorXd> t(nc);
#pragma omp parallel for schedule(dynamic, 4)
  for (int c = 0; c < nc; ++c) {
    const Impl::Cluster& cl = s.clusters[c];
    Eigen::VectorXd r(cl.unknowns.size());
    for (std::size_t a = 0; a < cl.unknowns.size(); ++a) r(a) = v(cl.unknowns[a]);
    t[c] = cl.lu.solve(r);
  }
  Eigen::VectorXd g(ng);
  if (ng > 0) {
    for (int k = 0; k < ng; ++k) g(k) = v(s.globals[k]);
    for (int c = 0; c < nc; ++c) {
      const Impl::Cluster& cl = s.clusters[c];
      for (std::size_t a = 0; a < cl.unknowns.size(); ++a)
        g.noalias() -= s.F.col(cl.unknowns[a]) * t[c](a);
    }
    g = s.schur.solve(g);
    for (int k = 0; k < ng; ++k) v(s.globals[k]) = g(k);
  }
  for (int c = 0; c < nc; ++c) {
    const Impl::Cluster& cl = s.clusters[c];
    if (ng > 0) t[c].noalias() -= cl.W * g;
    for (std::size_t a = 0; a < cl.unknowns.size(); ++a) v(cl.unknowns[a]) = t[c](a);
  }
}

Eigen::VectorXd CompressedSystem3::Solve(const Eigen::VectorXd& guess,
                                         CompressedStats3* stats) const {
  const Impl& s = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::VectorXd x = guess.size() == s.L.size ? guess : Eigen::VectorXd::Zero(s.L.size);
  const auto apply = [&](const Eigen::VectorXd& in, Eigen::VectorXd& out) { Apply(in, out); };
  const auto precondition = [&](Eigen::VectorXd& v) { Precondition(v); };
  const GmresResult r = Gmres(apply, precondition, s.b, s.compress.gmres_tolerance,
                              s.compress.gmres_restart, s.compress.gmres_max_iterations, x);
  CompressedStats3 st = s.stats;
  st.iterations = r.iterations;
  st.cycles = r.cycles;
  st.residual = r.residual;
  st.converged = r.converged;
  st.solve_s = Seconds(t0);
  if (stats) *stats = st;
  if (!r.converged) {
    std::ostringstream os;
    os << "3-D compressed solve: GMRES did not reach the relative residual "
       << s.compress.gmres_tolerance << " in " << r.iterations << " iterations (residual "
       << r.residual << "); raise gmres_max_iterations or use the dense solver";
    throw InputError(os.str());
  }
  return x;
}

Solution3 SolveCompressed(const Mesh& mesh, const SolveOptions3& options,
                          const CompressOptions3& compress, CompressedStats3* stats) {
  const CompressedSystem3 system(mesh, options, compress);
  const Eigen::VectorXd x = system.Solve({}, stats);
  return Unpack(mesh, system.layout(), x);
}

}  // namespace efish::bem3d
