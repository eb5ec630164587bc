#include "efish/bem3d/compressed_step.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "compressed_parts.h"
#include "efish/core/error.h"
#include "efish/core/gmres.h"

namespace efish::bem3d {

using detail::Seconds;

struct CompressedStep3::Impl {
  Mesh scene, combined;
  SolveOptions3 options;
  CompressOptions3 compress;
  int step_iterations = 200;
  std::vector<Facet> scene_facets;
  int s0 = 0;  // the scene's triangles
  // The scene's own layers and near-field blocks, kept across steps (factored at the first step,
  // with its layout: the scene's unknowns come first in every combined layout, the globals last).
  detail::Layer G_ss, H_ss;
  std::vector<detail::NearCluster> scene_clusters;
  int scene_globals = -1;  // the globals' count the scene's clusters were factored with
  double scene_bytes = 0.0;
  int scene_unknowns = 0;  // the scene's triangles' unknowns and floating potentials
  // The last step's unknowns, for the next start: the scene's and C as they were, the robot's
  // per triangle (its centroid, its kind: KindOf, and its
  // primary unknown's value).
  Eigen::VectorXd last;
  int last_constant = -1;
  struct Sample {
    Vec3 centroid;
    int kind;
    double value;
  };
  std::vector<Sample> last_robot;

  void CompressScene();
  Eigen::VectorXd Guess(const Mesh& mesh, const Layout& L) const;
  void Keep(const Mesh& mesh, const Layout& L, const Eigen::VectorXd& x);
};

void CompressedStep3::Impl::CompressScene() {
  const Layout L = LayoutOf(scene, options);
  scene_unknowns = L.size - (L.constant >= 0 ? 1 : 0);
  const detail::Densities d = detail::Densities::Of(scene, L);
  std::vector<int> rows(s0);
  for (int m = 0; m < s0; ++m) rows[m] = m;
  G_ss = detail::CompressLayer(scene_facets, rows, nullptr, d.q_cols, false, compress.hmatrix);
  H_ss = detail::CompressLayer(scene_facets, std::move(rows), G_ss.row_tree, d.phi_cols, true,
                               compress.hmatrix);
}

namespace {
// A robot triangle's kind for the warm start: its electrode's id (Dirichlet), or -2 (the skin).
int KindOf(const Triangle& t) {
  return t.bc.type == Bc::kDirichlet ? t.bc.electrode : -2;
}
}  // namespace

// The last step's unknowns where they mean the same now: the scene's (numbered first in every
// combined layout) and C (last); each robot triangle's from the last step's nearest triangle of
// its kind (the robot moves a little between steps and its triangulation may change).
Eigen::VectorXd CompressedStep3::Impl::Guess(const Mesh& mesh, const Layout& L) const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(L.size);
  if (last.size() == 0) return x;
  x.head(scene_unknowns) = last.head(scene_unknowns);
  if (L.constant >= 0 && last_constant >= 0) x(L.constant) = last(last_constant);
  if (last_robot.empty()) return x;
  // The last robot's triangles in cells of a grid about twice their mean spacing.
  double spacing = 0.0;
  hmatrix::Box box;
  for (const Sample& p : last_robot) box.Add(p.centroid);
  const Vec3 extent = (box.hi - box.lo).cwiseMax(1e-9);
  spacing = 2.0 * std::cbrt(extent.prod() / static_cast<double>(last_robot.size()));
  spacing = std::max(spacing, 1e-9);
  const auto cell = [&](const Vec3& p, int a) {
    return static_cast<long long>(std::floor((p[a] - box.lo[a]) / spacing));
  };
  std::unordered_map<long long, std::vector<int>> grid;
  const auto key = [](long long i, long long j, long long k) {
    return (i * 73856093LL) ^ (j * 19349663LL) ^ (k * 83492791LL);
  };
  for (int p = 0; p < static_cast<int>(last_robot.size()); ++p) {
    const Vec3& c = last_robot[p].centroid;
    grid[key(cell(c, 0), cell(c, 1), cell(c, 2))].push_back(p);
  }
  for (int m = s0; m < mesh.size(); ++m) {
    const Vec3 c = mesh.FacetOf(m).centroid;
    const int kind = KindOf(mesh.triangles[m]);
    int best = -1;
    double d2 = 1e300;
    const auto look = [&](int p) {
      const Sample& q = last_robot[p];
      const double d = (q.centroid - c).squaredNorm();
      if (q.kind == kind && d < d2) {
        d2 = d;
        best = p;
      }
    };
    const long long i0 = cell(c, 0), j0 = cell(c, 1), k0 = cell(c, 2);
    for (long long i = i0 - 1; i <= i0 + 1; ++i)
      for (long long j = j0 - 1; j <= j0 + 1; ++j)
        for (long long k = k0 - 1; k <= k0 + 1; ++k) {
          const auto it = grid.find(key(i, j, k));
          if (it != grid.end())
            for (int p : it->second) look(p);
        }
    if (best < 0)  // none of its kind near: all of them
      for (int p = 0; p < static_cast<int>(last_robot.size()); ++p) look(p);
    if (best >= 0) x(L.primary[m]) = last_robot[best].value;
  }
  return x;
}

void CompressedStep3::Impl::Keep(const Mesh& mesh, const Layout& L, const Eigen::VectorXd& x) {
  last = x;
  last_constant = L.constant;
  last_robot.clear();
  for (int m = s0; m < mesh.size(); ++m)
    last_robot.push_back({mesh.FacetOf(m).centroid, KindOf(mesh.triangles[m]), x(L.primary[m])});
}

CompressedStep3::CompressedStep3(Mesh scene, SolveOptions3 options, CompressOptions3 compress,
                                 int step_iterations)
    : impl_(std::make_unique<Impl>()) {
  CheckCompressOptions(compress);
  if (step_iterations < 1) throw InputError("3-D compressed step: step_iterations must be >= 1");
  Impl& s = *impl_;
  s.scene = std::move(scene);
  s.options = std::move(options);
  s.compress = compress;
  s.step_iterations = step_iterations;
  s.scene_facets = FacetsOf(s.scene);
  s.s0 = s.scene.size();
  if (s.s0 > 0) s.CompressScene();
}

CompressedStep3::~CompressedStep3() = default;

const Mesh& CompressedStep3::combined() const {
  return impl_->combined;
}

Solution3 CompressedStep3::Solve(const Mesh& robot, StepStats3* stats) {
  Impl& s = *impl_;
  for (const Boundary& b : robot.boundaries)
    if (b.kind != BoundaryKind::kMixed)
      throw InputError("3-D compressed step: the robot's boundary '" + b.name +
                       "' is a floating or transmission body; the step holds robots of "
                       "Dirichlet and Neumann triangles");
  s.combined = s.scene;
  Append(s.combined, robot);
  const Mesh& mesh = s.combined;
  const Layout L = LayoutOf(mesh, s.options);
  StepStats3 st;
  Eigen::VectorXd x = s.Guess(mesh, L);
  const auto keep = [&] {
    s.Keep(mesh, L, x);
    if (stats) *stats = st;
    return Unpack(mesh, L, x);
  };
  // A fresh compressed solve of the whole mesh (from x), its statistics the step's.
  const auto fresh = [&] {
    const CompressedSystem3 system(mesh, s.options, s.compress);
    x = system.Solve(x, &st.solve);
    st.compress_s = st.solve.compress_s;
    st.precondition_s = st.solve.precondition_s;
    st.gmres_s = st.solve.solve_s;
    st.robot_bytes = static_cast<double>(st.solve.bytes + st.solve.preconditioner_bytes);
    st.check_residual = st.solve.residual;
  };
  if (s.s0 == 0 || robot.size() == 0) {  // no scene or no robot: a solve of what there is
    fresh();
    return keep();
  }
  const int n = mesh.size(), s0 = s.s0;
  std::vector<Facet> facets = s.scene_facets;
  for (int m = s0; m < n; ++m) facets.push_back(mesh.FacetOf(m));
  detail::LayeredSystem sys;
  sys.mesh = &mesh;
  sys.L = &L;
  sys.d = detail::Densities::Of(mesh, L);
  // The robot's rows and the robot's columns of each layer (the scene's are the scene layers').
  std::vector<int> rows, q_cols, phi_cols;
  for (int m = s0; m < n; ++m) rows.push_back(m);
  for (int m : sys.d.q_cols)
    if (m >= s0) q_cols.push_back(m);
  for (int m : sys.d.phi_cols)
    if (m >= s0) phi_cols.push_back(m);
  auto t0 = std::chrono::steady_clock::now();
  const hmatrix::Options& o = s.compress.hmatrix;
  detail::Layer G_rr = detail::CompressLayer(facets, rows, nullptr, q_cols, false, o);
  detail::Layer H_rr = detail::CompressLayer(facets, rows, G_rr.row_tree, phi_cols, true, o);
  detail::Layer G_rs = detail::CompressLayer(facets, rows, G_rr.row_tree, s.G_ss.cols, false, o);
  detail::Layer H_rs = detail::CompressLayer(facets, rows, G_rr.row_tree, s.H_ss.cols, true, o);
  detail::Layer G_sr =
      detail::CompressLayer(facets, s.G_ss.rows, s.G_ss.row_tree, q_cols, false, o);
  detail::Layer H_sr =
      detail::CompressLayer(facets, s.H_ss.rows, s.G_ss.row_tree, phi_cols, true, o);
  sys.G = {&s.G_ss, &G_sr, &G_rs, &G_rr};
  sys.H = {&s.H_ss, &H_sr, &H_rs, &H_rr};
  sys.G_inside = {&s.G_ss};  // the transmission bodies are the scene's
  sys.H_inside = {&s.H_ss};
  sys.FormRhs(facets, s.options);
  st.compress_s = Seconds(t0);

  t0 = std::chrono::steady_clock::now();
  const detail::Globals globals = detail::Globals::Of(L);
  const int ng = static_cast<int>(globals.which.size());
  if (s.scene_globals != ng) {
    s.scene_clusters =
        detail::FactorClusters(mesh, L, globals, s.G_ss, s.H_ss, 0, s.compress.precondition_size);
    s.scene_globals = ng;
    s.scene_bytes = static_cast<double>((s.G_ss.h ? s.G_ss.h->Bytes() : 0) +
                                        (s.H_ss.h ? s.H_ss.h->Bytes() : 0));
    for (const detail::NearCluster& c : s.scene_clusters) s.scene_bytes += c.Bytes();
  }
  const std::vector<detail::NearCluster> robot_clusters =
      detail::FactorClusters(mesh, L, globals, G_rr, H_rr, s0, s.compress.precondition_size);
  std::vector<const detail::NearCluster*> clusters;
  for (const detail::NearCluster& c : s.scene_clusters) clusters.push_back(&c);
  for (const detail::NearCluster& c : robot_clusters) clusters.push_back(&c);
  const detail::NearPreconditioner P(std::move(clusters), mesh, L, facets, globals);
  st.precondition_s = Seconds(t0);
  // Memory: the scene's layers and clusters (kept) and the step's.
  CompressedStats3& cs = st.solve;
  std::size_t robot_bytes = 0;
  for (const detail::Layer* l : {&s.G_ss, &s.H_ss, &G_rr, &H_rr, &G_rs, &H_rs, &G_sr, &H_sr}) {
    if (!l->h) continue;
    cs.bytes += l->h->Bytes();
    if (l != &s.G_ss && l != &s.H_ss) robot_bytes += l->h->Bytes();
    cs.max_rank = std::max(cs.max_rank, l->h->MaxRank());
  }
  for (const detail::NearCluster& c : s.scene_clusters) cs.preconditioner_bytes += c.Bytes();
  for (const detail::NearCluster& c : robot_clusters) {
    cs.preconditioner_bytes += c.Bytes();
    robot_bytes += c.Bytes();
  }
  st.robot_bytes = static_cast<double>(robot_bytes);
  st.scene_bytes = s.scene_bytes;

  t0 = std::chrono::steady_clock::now();
  const auto apply = [&](const Eigen::VectorXd& in, Eigen::VectorXd& out) { sys.Apply(in, out); };
  const auto precondition = [&](Eigen::VectorXd& v) { P.Apply(v); };
  const GmresResult r = Gmres(apply, precondition, sys.b, s.compress.gmres_tolerance,
                              s.compress.gmres_restart, s.step_iterations, x);
  // The residual recomputed from the product, not GMRES's own estimate.
  Eigen::VectorXd Ax;
  sys.Apply(x, Ax);
  const double bn = sys.b.norm();
  st.check_residual = bn > 0 ? (sys.b - Ax).norm() / bn : (sys.b - Ax).norm();
  st.gmres_s = Seconds(t0);
  cs.triangles = n;
  cs.unknowns = L.size;
  detail::Record(r, cs);
  cs.dense_bytes = sizeof(double) * static_cast<std::size_t>(L.size) * L.size;
  cs.compress_s = st.compress_s;
  cs.precondition_s = st.precondition_s;
  cs.solve_s = st.gmres_s;
  if (!r.converged || !(st.check_residual <= 10.0 * s.compress.gmres_tolerance)) {
    st.fell_back = true;
    x = Eigen::VectorXd::Zero(L.size);
    fresh();
  }
  return keep();
}

}  // namespace efish::bem3d
