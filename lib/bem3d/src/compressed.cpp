#include "efish/bem3d/compressed.h"

#include <algorithm>
#include <chrono>
#include <sstream>

#include "compressed_parts.h"
#include "efish/core/error.h"
#include "efish/core/gmres.h"
#include "pair_entries.h"

namespace efish::bem3d {

using detail::Seconds;

void CheckCompressOptions(const CompressOptions& c) {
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

struct CompressedSystem::Impl {
  const Mesh& mesh;
  SolveOptions options;
  CompressOptions compress;
  Layout L;
  std::vector<Facet> facets;
  detail::Layer G, H;  // over every row, each over its layer's columns
  detail::LayeredSystem system;
  std::vector<detail::NearCluster> clusters;
  std::unique_ptr<detail::NearPreconditioner> preconditioner;
  CompressedStats stats;

  Impl(const Mesh& m, const SolveOptions& o, const CompressOptions& c)
      : mesh(m), options(o), compress(c) {}

  void Build();
};

void CompressedSystem::Impl::Build() {
  const int n = mesh.size();
  facets = FacetsOf(mesh);
  L = LayoutOf(mesh, options);
  system.mesh = &mesh;
  system.L = &L;
  system.d = detail::Densities::Of(mesh, L);
  auto t0 = std::chrono::steady_clock::now();
  std::vector<int> all(n);
  for (int m = 0; m < n; ++m) all[m] = m;
  G = detail::CompressLayer(facets, all, nullptr, system.d.q_cols, false, compress.hmatrix);
  H = detail::CompressLayer(facets, std::move(all), G.row_tree, system.d.phi_cols, true,
                            compress.hmatrix);
  stats.compress_s = Seconds(t0);
  system.G = system.G_inside = {&G};
  system.H = system.H_inside = {&H};
  system.FormRhs(facets, options);

  t0 = std::chrono::steady_clock::now();
  const detail::Globals globals = detail::Globals::Of(L);
  clusters = detail::FactorClusters(mesh, L, globals, G, H, compress.precondition_size);
  std::vector<const detail::NearCluster*> of;
  for (const detail::NearCluster& c : clusters) {
    of.push_back(&c);
    stats.preconditioner_bytes += c.Bytes();
  }
  preconditioner = std::make_unique<detail::NearPreconditioner>(of, mesh, L, facets, globals);
  stats.precondition_s = Seconds(t0);
  stats.triangles = n;
  stats.unknowns = L.size;
  // A layer without columns (no flux or no potential to carry) is absent.
  int layers = 0;
  for (const detail::Layer* l : {&G, &H}) {
    if (!l->h) continue;
    stats.bytes += l->h->Bytes();
    stats.max_rank = std::max(stats.max_rank, l->h->MaxRank());
    stats.mean_rank += l->h->MeanRank();
    ++layers;
  }
  if (layers > 0) stats.mean_rank /= layers;
  stats.dense_bytes = sizeof(double) * static_cast<std::size_t>(L.size) * L.size;
}

CompressedSystem::CompressedSystem(const Mesh& mesh, const SolveOptions& options,
                                   const CompressOptions& compress)
    : impl_(std::make_unique<Impl>(mesh, options, compress)) {
  CheckCompressOptions(compress);
  if (mesh.triangles.empty()) throw InputError("the 3-D BEM mesh is empty");
  if (options.incident && mesh.Bounded())
    throw InputError("an incident field is only meaningful in unbounded water");
  impl_->Build();
}

CompressedSystem::~CompressedSystem() = default;

const Layout& CompressedSystem::layout() const {
  return impl_->L;
}
const Eigen::VectorXd& CompressedSystem::rhs() const {
  return impl_->system.b;
}
const hmatrix::HMatrix& CompressedSystem::single_layer() const {
  if (!impl_->G.h) throw InternalError("CompressedSystem: no triangle carries a flux");
  return *impl_->G.h;
}
const hmatrix::HMatrix& CompressedSystem::double_layer() const {
  if (!impl_->H.h) throw InternalError("CompressedSystem: no triangle carries a potential");
  return *impl_->H.h;
}
CompressedStats CompressedSystem::Stats() const {
  return impl_->stats;
}

void CompressedSystem::Apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  impl_->system.Apply(x, y);
}

void CompressedSystem::Precondition(Eigen::VectorXd& v) const {
  impl_->preconditioner->Apply(v);
}

Eigen::VectorXd CompressedSystem::Solve(const Eigen::VectorXd& guess,
                                        CompressedStats* stats) const {
  const Impl& s = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::VectorXd x = guess.size() == s.L.size ? guess : Eigen::VectorXd::Zero(s.L.size);
  const auto apply = [&](const Eigen::VectorXd& in, Eigen::VectorXd& out) { Apply(in, out); };
  const auto precondition = [&](Eigen::VectorXd& v) { Precondition(v); };
  const GmresResult r = Gmres(apply, precondition, s.system.b, s.compress.gmres_tolerance,
                              s.compress.gmres_restart, s.compress.gmres_max_iterations, x);
  CompressedStats st = s.stats;
  detail::Record(r, st);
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

Solution SolveCompressed(const Mesh& mesh, const SolveOptions& options,
                         const CompressOptions& compress, CompressedStats* stats) {
  const CompressedSystem system(mesh, options, compress);
  const Eigen::VectorXd x = system.Solve({}, stats);
  return Unpack(mesh, system.layout(), x);
}

}  // namespace efish::bem3d
