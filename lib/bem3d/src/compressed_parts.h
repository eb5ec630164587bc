// The parts that the compressed solve of one mesh (compressed.cpp) and the compressed step of
// a moving robot (compressed_step.cpp) share (docs/bem3d.md "The compressed solve"): the layers'
// entries for the H-matrices, cluster trees of triangle subsets, and the near-field
// preconditioner (a block LU per cluster of the row tree, the global unknowns bordered by their
// Schur complement).
#pragma once

#include <Eigen/LU>
#include <chrono>
#include <span>
#include <vector>

#include "efish/bem3d/compressed.h"
#include "efish/bem3d/solver.h"
#include "efish/core/gmres.h"
#include "efish/hmatrix/hmatrix.h"

namespace efish::bem3d::detail {

inline double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// GMRES's account of a solve into its statistics.
inline void Record(const GmresResult& r, CompressedStats& st) {
  st.iterations = r.iterations;
  st.cycles = r.cycles;
  st.residual = r.residual;
  st.initial_residual = r.initial_residual;
  st.converged = r.converged;
}

// One layer at the centroids of the row triangles `rows[i]` from the column triangles
// `cols[j]` (the entries' own numbering: i, j index these lists): the single layer, or the
// double layer with its jump 1/2 on the diagonal.
class LayerEntries final : public hmatrix::Entries {
 public:
  LayerEntries(const std::vector<Facet>& facets, const std::vector<int>& rows,
               const std::vector<int>& cols, bool dbl)
      : facets_(facets), rows_(rows), cols_(cols), dbl_(dbl) {}
  int Count() const override { return 1; }
  void Fill(std::span<const int> rows, std::span<const int> cols,
            std::span<Eigen::MatrixXd* const> out) const override;

 private:
  const std::vector<Facet>& facets_;
  const std::vector<int>& rows_;
  const std::vector<int>& cols_;
  bool dbl_;
};

// A cluster tree of the triangles `which` (numbered 0.. in that list).
std::shared_ptr<const hmatrix::ClusterTree> TreeOf(const std::vector<Facet>& facets,
                                                   const std::vector<int>& which, int leaf_size);

// One layer over a subset of rows and columns: the H-matrix (absent when either is empty).
struct Layer {
  std::vector<int> rows, cols;  // the triangles, in the H-matrix's element numbering
  std::shared_ptr<const hmatrix::ClusterTree> row_tree;
  std::unique_ptr<hmatrix::HMatrix> h;
  // y(rows[i]) += (A x)(i) with x(j) = v(cols[j]) (v, y per triangle of the mesh).
  void AddProduct(const Eigen::VectorXd& v, Eigen::VectorXd& y) const;
};
// Compresses one layer: rows x cols, the row tree given (shared between layers) or built.
Layer CompressLayer(const std::vector<Facet>& facets, std::vector<int> rows,
                    std::shared_ptr<const hmatrix::ClusterTree> row_tree, std::vector<int> cols,
                    bool dbl, const hmatrix::Options& options);

// Where each triangle's phi and q come from in the unknowns (-1: known, or none), its known
// data, and the triangles whose phi / q is unknown or known and not zero (the layers' columns:
// on the insulating walls q is known and zero, so G has no column there).
struct Densities {
  std::vector<int> phi_of, q_of;
  Eigen::VectorXd phi_known, q_known;
  std::vector<int> phi_cols, q_cols;
  static Densities Of(const Mesh& mesh, const Layout& L);
};

// The system of efish/bem3d/solver.h applied through layers that together cover every row and
// every column once: y = A x and its right-hand side.
struct LayeredSystem {
  const Mesh* mesh = nullptr;
  const Layout* L = nullptr;
  Densities d;
  std::vector<const Layer*> G, H;  // summed
  // The layers that hold the transmission bodies' own blocks (their inside BIEs).
  std::vector<const Layer*> G_inside, H_inside;
  std::vector<int> transmission_bodies;
  struct Entry {
    int row, col;
    double value;
  };
  std::vector<Entry> global_rows;  // the floating bodies' and C's rows
  Eigen::VectorXd b;

  // The layers' sums H phi and G q over every row, from per-triangle phi and q.
  static void Layers(const std::vector<const Layer*>& G, const std::vector<const Layer*>& H, int n,
                     const Eigen::VectorXd& phi, const Eigen::VectorXd& q, Eigen::VectorXd& Hphi,
                     Eigen::VectorXd& Gq);
  // d, transmission_bodies, global_rows and b (phi_inc - H phi_known + G q_known on the BIE
  // rows, C's row from the Neumann data), the layers set.
  void FormRhs(const std::vector<Facet>& facets, const SolveOptions& options);
  void Apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
};

// One block of the near-field preconditioner: the unknowns of its triangles, the LU of the
// system's block between them (couplings to other clusters left out) and W = B^-1 E, E its rows
// over the global unknowns (those of no triangle: floating potentials, C).
struct NearCluster {
  std::vector<int> unknowns;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::MatrixXd W;
  std::size_t Bytes() const { return sizeof(double) * (lu.matrixLU().size() + W.size()); }
};

// The ordinal of each unknown among the globals (-1: a triangle's), and their count.
struct Globals {
  std::vector<int> of;     // per unknown
  std::vector<int> which;  // the global unknowns, ascending
  static Globals Of(const Layout& L);
};

// The clusters of the row tree of layers G (over q columns) and H (over phi columns, with the
// jump) that share it: its largest nodes of at most `size` triangles, each block gathered from
// the layers' blocks whose rows lie in it and filled with the system's entries (PairEntries), C's
// column included. The layers share their rows (row element k is triangle rows[k]); their
// columns that are not rows are left out. In parallel.
std::vector<NearCluster> FactorClusters(const Mesh& mesh, const Layout& L, const Globals& globals,
                                        const Layer& G, const Layer& H, int size);

// The block-diagonal preconditioner over the clusters given, the globals bordered: their rows
// (floating bodies' zero net current, C's row) over every unknown and the Schur complement.
class NearPreconditioner {
 public:
  NearPreconditioner(std::vector<const NearCluster*> clusters, const Mesh& mesh, const Layout& L,
                     const std::vector<Facet>& facets, const Globals& globals);
  void Apply(Eigen::VectorXd& v) const;  // v <- M^-1 v

 private:
  std::vector<const NearCluster*> clusters_;
  std::vector<int> globals_;
  Eigen::MatrixXd F_;  // the global rows over every unknown
  Eigen::PartialPivLU<Eigen::MatrixXd> schur_;
};

}  // namespace efish::bem3d::detail
