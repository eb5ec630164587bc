#include "compressed_parts.h"

#include <exception>

#include "efish/bem3d/kernels.h"
#include "efish/core/error.h"
#include "pair_entries.h"

namespace efish::bem3d::detail {

void LayerEntries::Fill(std::span<const int> rows, std::span<const int> cols,
                        std::span<Eigen::MatrixXd* const> out) const {
  Eigen::MatrixXd& A = *out[0];
  for (std::size_t b = 0; b < cols.size(); ++b) {
    const int m = cols_[cols[b]];
    for (std::size_t a = 0; a < rows.size(); ++a) {
      const int l = rows_[rows[a]];
      const Vec3& x = facets_[l].centroid;
      A(a, b) = dbl_ ? (l == m ? 0.5 : TriangleDoubleLayer(x, facets_[m].p))
                     : TriangleLayers(x, facets_[m].p).single;
    }
  }
}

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

void Layer::AddProduct(const Eigen::VectorXd& v, Eigen::VectorXd& y) const {
  if (!h) return;
  Eigen::VectorXd x(cols.size()), out;
  for (std::size_t k = 0; k < cols.size(); ++k) x(k) = v(cols[k]);
  h->Apply(x, out);
  for (std::size_t k = 0; k < rows.size(); ++k) y(rows[k]) += out(k);
}

Layer CompressLayer(const std::vector<Facet>& facets, std::vector<int> rows,
                    std::shared_ptr<const hmatrix::ClusterTree> row_tree, std::vector<int> cols,
                    bool dbl, const hmatrix::Options& options) {
  Layer layer;
  layer.rows = std::move(rows);
  layer.cols = std::move(cols);
  layer.row_tree = row_tree ? std::move(row_tree) : TreeOf(facets, layer.rows, options.leaf_size);
  if (layer.rows.empty() || layer.cols.empty()) return layer;
  layer.h = std::make_unique<hmatrix::HMatrix>(
      std::move(hmatrix::Compress(layer.row_tree, TreeOf(facets, layer.cols, options.leaf_size),
                                  LayerEntries(facets, layer.rows, layer.cols, dbl), options)[0]));
  return layer;
}

Densities Densities::Of(const Mesh& mesh, const Layout& L) {
  const int n = mesh.size();
  Densities d;
  d.phi_of.assign(n, -1);
  d.q_of.assign(n, -1);
  d.phi_known = Eigen::VectorXd::Zero(n);
  d.q_known = Eigen::VectorXd::Zero(n);
  for (int m = 0; m < n; ++m) {
    const Triangle& t = mesh.triangles[m];
    switch (mesh.boundaries[t.boundary].kind) {
      case BoundaryKind::kMixed:
        if (t.bc.type == Bc::kDirichlet) {
          d.q_of[m] = L.primary[m];
          d.phi_known(m) = t.bc.value;
        } else {
          d.phi_of[m] = L.primary[m];
          d.q_known(m) = t.bc.value;
        }
        break;
      case BoundaryKind::kFloating:
        d.q_of[m] = L.primary[m];
        d.phi_of[m] = L.floating[t.boundary];
        break;
      case BoundaryKind::kTransmission:
        d.phi_of[m] = L.primary[m];
        d.q_of[m] = L.transmission[m];
        break;
    }
    if (d.q_of[m] >= 0 || d.q_known(m) != 0.0) d.q_cols.push_back(m);
    if (d.phi_of[m] >= 0 || d.phi_known(m) != 0.0) d.phi_cols.push_back(m);
  }
  return d;
}

void LayeredSystem::Layers(const std::vector<const Layer*>& G, const std::vector<const Layer*>& H,
                           int n, const Eigen::VectorXd& phi, const Eigen::VectorXd& q,
                           Eigen::VectorXd& Hphi, Eigen::VectorXd& Gq) {
  Hphi = Eigen::VectorXd::Zero(n);
  Gq = Eigen::VectorXd::Zero(n);
  for (const Layer* h : H) h->AddProduct(phi, Hphi);
  for (const Layer* g : G) g->AddProduct(q, Gq);
}

void LayeredSystem::FormRhs(const std::vector<Facet>& facets, const SolveOptions& options) {
  const int n = mesh->size();
  transmission_bodies.clear();
  for (std::size_t bi = 0; bi < mesh->boundaries.size(); ++bi)
    if (mesh->boundaries[bi].kind == BoundaryKind::kTransmission)
      transmission_bodies.push_back(static_cast<int>(bi));
  Eigen::VectorXd Hphi, Gq;
  Layers(G, H, n, d.phi_known, d.q_known, Hphi, Gq);
  b = Eigen::VectorXd::Zero(L->size);
  for (int l = 0; l < n; ++l) {
    b(L->primary[l]) = Gq(l) - Hphi(l);
    if (options.incident) b(L->primary[l]) += options.incident(facets[l].centroid);
  }
  // The rows that are not BIEs (the floating bodies', C's): kept as entries (l0 = l1 leaves C's
  // column out: Apply adds it), their right-hand side into b.
  global_rows.clear();
  const auto keep = [&](int row, int col, double v) { global_rows.push_back({row, col, v}); };
  const auto rhs = [&](int row, double v) { b(row) += v; };
  GlobalEntries(*mesh, *L, facets, 0, 0, 0, n, keep, rhs);
}

void LayeredSystem::Apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  const int n = mesh->size();
  Eigen::VectorXd phi(n), q(n), Hphi, Gq;
  for (int m = 0; m < n; ++m) {
    phi(m) = d.phi_of[m] >= 0 ? x(d.phi_of[m]) : 0.0;
    q(m) = d.q_of[m] >= 0 ? x(d.q_of[m]) : 0.0;
  }
  Layers(G, H, n, phi, q, Hphi, Gq);
  y = Eigen::VectorXd::Zero(L->size);
  const double C = L->constant >= 0 ? x(L->constant) : 0.0;
  for (int l = 0; l < n; ++l) y(L->primary[l]) = Hphi(l) - Gq(l) - C;
  // Each transmission body's inside BIE over its own triangles:
  // 1/2 phi_l - sum_{m != l} H_lm phi_m + (1 / ratio) sum G_lm q_m = phi_l - (H phi)_l + ...
  for (int bi : transmission_bodies) {
    const Boundary& body = mesh->boundaries[bi];
    Eigen::VectorXd pb = Eigen::VectorXd::Zero(n), qb = Eigen::VectorXd::Zero(n);
    for (int m = body.first; m < body.first + body.count; ++m) {
      pb(m) = phi(m);
      qb(m) = q(m);
    }
    Layers(G_inside, H_inside, n, pb, qb, Hphi, Gq);
    for (int l = body.first; l < body.first + body.count; ++l)
      y(L->transmission[l]) = phi(l) - Hphi(l) + Gq(l) / body.conductivity_ratio;
  }
  for (const Entry& e : global_rows) y(e.row) += e.value * x(e.col);
}

Globals Globals::Of(const Layout& L) {
  std::vector<char> owned(L.size, 0);
  for (std::size_t m = 0; m < L.primary.size(); ++m) {
    owned[L.primary[m]] = 1;
    if (L.transmission[m] >= 0) owned[L.transmission[m]] = 1;
  }
  Globals g;
  g.of.assign(L.size, -1);
  for (int u = 0; u < L.size; ++u)
    if (!owned[u]) {
      g.of[u] = static_cast<int>(g.which.size());
      g.which.push_back(u);
    }
  return g;
}

std::vector<NearCluster> FactorClusters(const Mesh& mesh, const Layout& L, const Globals& globals,
                                        const Layer& G, const Layer& H, int size) {
  const hmatrix::ClusterTree& tree = *H.row_tree;
  if (G.row_tree != H.row_tree || G.rows != H.rows)
    throw InternalError("FactorClusters: the layers' rows differ");
  const std::vector<int>& rows = H.rows;  // row element k is triangle rows[k]
  const int n = tree.size();
  // Each triangle's row element (-1: not a row).
  std::vector<int> element_of(mesh.size(), -1);
  for (int k = 0; k < n; ++k) element_of[rows[k]] = k;
  // Clusters: the largest tree nodes of at most `size` triangles.
  std::vector<int> node_of_cluster;
  if (n > 0) {
    std::vector<int> stack = {0};
    while (!stack.empty()) {
      const int id = stack.back();
      stack.pop_back();
      const hmatrix::ClusterTree::Node& node = tree.nodes[id];
      if (node.size() <= size || node.Leaf()) {
        node_of_cluster.push_back(id);
      } else {
        stack.push_back(node.right);
        stack.push_back(node.left);
      }
    }
  }
  const int nc = static_cast<int>(node_of_cluster.size());
  std::vector<int> cluster_of_position(n);
  for (int c = 0; c < nc; ++c) {
    const auto& node = tree.nodes[node_of_cluster[c]];
    for (int k = node.begin; k < node.end; ++k) cluster_of_position[k] = c;
  }
  // Each unknown: its place in its cluster.
  std::vector<int> local(L.size, -1);
  std::vector<NearCluster> clusters(nc);
  for (int c = 0; c < nc; ++c) {
    const auto& node = tree.nodes[node_of_cluster[c]];
    for (int k = node.begin; k < node.end; ++k) {
      const int m = rows[tree.order[k]];
      for (int u : {L.primary[m], L.transmission[m]}) {
        if (u < 0) continue;
        local[u] = static_cast<int>(clusters[c].unknowns.size());
        clusters[c].unknowns.push_back(u);
      }
    }
  }
  const int ng = static_cast<int>(globals.which.size());
  // Each layer's blocks whose rows lie in one cluster, by cluster (a block above the clusters
  // couples different clusters only, or is left out of the preconditioner).
  const auto by_cluster = [&](const Layer& layer) {
    std::vector<std::vector<int>> of(nc);
    if (!layer.h) return of;
    for (int k = 0; k < static_cast<int>(layer.h->blocks().size()); ++k) {
      const hmatrix::BlockIndex& ix = layer.h->blocks()[k].index;
      const int c = cluster_of_position[ix.row0];
      if (cluster_of_position[ix.row0 + ix.rows - 1] == c) of[c].push_back(k);
    }
    return of;
  };
  const std::vector<std::vector<int>> g_blocks = by_cluster(G), h_blocks = by_cluster(H);
  const auto no_rhs = [](int, double) {};
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic, 1)
  for (int c = 0; c < nc; ++c) {
    try {
      NearCluster& cl = clusters[c];
      const auto& node = tree.nodes[node_of_cluster[c]];
      const int t0 = node.begin, nt = node.size();
      // The layers between the cluster's own triangles (by tree position): where a layer has no
      // column, its entry is never used (it would multiply known zero data).
      Eigen::MatrixXd Gc = Eigen::MatrixXd::Zero(nt, nt), Hc = Eigen::MatrixXd::Zero(nt, nt);
      const auto gather = [&](const Layer& layer, const std::vector<int>& blocks,
                              Eigen::MatrixXd& out) {
        if (!layer.h) return;
        const hmatrix::ClusterTree& ct = layer.h->col_tree();
        for (int k : blocks) {
          const hmatrix::Block& blk = layer.h->blocks()[k];
          const hmatrix::BlockIndex& ix = blk.index;
          for (int j = 0; j < ix.cols; ++j) {
            const int e = element_of[layer.cols[ct.order[ix.col0 + j]]];
            if (e < 0) continue;
            const int pm = tree.position[e] - t0;
            if (pm < 0 || pm >= nt) continue;
            for (int i = 0; i < ix.rows; ++i) out(ix.row0 - t0 + i, pm) = blk.At(i, j);
          }
        }
      };
      gather(G, g_blocks[c], Gc);
      gather(H, h_blocks[c], Hc);
      const int k = static_cast<int>(cl.unknowns.size());
      Eigen::MatrixXd B = Eigen::MatrixXd::Zero(k, k), E = Eigen::MatrixXd::Zero(k, ng);
      // The rows of this cluster over its own unknowns (B) or the globals (E).
      const auto add = [&](int row, int col, double v) {
        if (globals.of[row] >= 0) return;
        if (globals.of[col] >= 0) {
          E(local[row], globals.of[col]) += v;
        } else if (local[col] >= 0 && local[col] < k && cl.unknowns[local[col]] == col) {
          B(local[row], local[col]) += v;
        }
      };
      for (int j = 0; j < nt; ++j) {
        const int m = rows[tree.order[t0 + j]];
        for (int i = 0; i < nt; ++i) {
          const int l = rows[tree.order[t0 + i]];
          const double jump = l == m ? 0.5 : 0.0;
          PairEntries(mesh, L, l, m, Gc(i, j), Hc(i, j) - jump, jump, add, no_rhs);
        }
      }
      if (L.constant >= 0)  // C's column in the cluster's BIE rows
        for (int i = 0; i < nt; ++i)
          E(local[L.primary[rows[tree.order[t0 + i]]]], globals.of[L.constant]) += -1.0;
      cl.lu.compute(B);
      if (ng > 0) cl.W = cl.lu.solve(E);
    } catch (...) {
#pragma omp critical(efish_bem3d_factor_clusters_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  return clusters;
}

NearPreconditioner::NearPreconditioner(std::vector<const NearCluster*> clusters, const Mesh& mesh,
                                       const Layout& L, const std::vector<Facet>& facets,
                                       const Globals& globals)
    : clusters_(std::move(clusters)), globals_(globals.which) {
  const int ng = static_cast<int>(globals_.size());
  if (ng == 0) return;
  F_ = Eigen::MatrixXd::Zero(ng, L.size);
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(ng, ng);
  const auto add = [&](int row, int col, double v) {
    const int g = globals.of[row];
    if (g < 0) return;  // C's column in the BIE rows: in the clusters' E
    if (globals.of[col] >= 0) {
      Z(g, globals.of[col]) += v;
    } else {
      F_(g, col) += v;
    }
  };
  const auto no_rhs = [](int, double) {};
  GlobalEntries(mesh, L, facets, 0, mesh.size(), 0, mesh.size(), add, no_rhs);
  for (const NearCluster* cl : clusters_)
    for (std::size_t a = 0; a < cl->unknowns.size(); ++a)
      Z.noalias() -= F_.col(cl->unknowns[a]) * cl->W.row(static_cast<int>(a));
  schur_.compute(Z);
}

void NearPreconditioner::Apply(Eigen::VectorXd& v) const {
  const int nc = static_cast<int>(clusters_.size());
  const int ng = static_cast<int>(globals_.size());
  std::vector<Eigen::VectorXd> t(nc);
#pragma omp parallel for schedule(dynamic, 4)
  for (int c = 0; c < nc; ++c) {
    const NearCluster& cl = *clusters_[c];
    Eigen::VectorXd r(cl.unknowns.size());
    for (std::size_t a = 0; a < cl.unknowns.size(); ++a) r(a) = v(cl.unknowns[a]);
    t[c] = cl.lu.solve(r);
  }
  Eigen::VectorXd g(ng);
  if (ng > 0) {
    for (int k = 0; k < ng; ++k) g(k) = v(globals_[k]);
    for (int c = 0; c < nc; ++c) {
      const NearCluster& cl = *clusters_[c];
      for (std::size_t a = 0; a < cl.unknowns.size(); ++a)
        g.noalias() -= F_.col(cl.unknowns[a]) * t[c](a);
    }
    g = schur_.solve(g);
    for (int k = 0; k < ng; ++k) v(globals_[k]) = g(k);
  }
  for (int c = 0; c < nc; ++c) {
    const NearCluster& cl = *clusters_[c];
    if (ng > 0) t[c].noalias() -= cl.W * g;
    for (std::size_t a = 0; a < cl.unknowns.size(); ++a) v(cl.unknowns[a]) = t[c](a);
  }
}

}  // namespace efish::bem3d::detail
