#include "efish/bem3d/compressed_step.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <unordered_map>

#include "compressed_parts.h"
#include "efish/core/error.h"
#include "efish/core/gmres.h"

namespace efish::bem3d {

using detail::Seconds;

struct CompressedStep::Impl {
  Mesh scene, combined;
  SolveOptions options;
  CompressOptions compress;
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
  // A rigid group's own layers (their rows: the group's triangles in the combined mesh) and its
  // preconditioner blocks, with the corners and conditions they were made from.
  struct KeptGroup {
    std::vector<Vec3> corners;  // the rows' vertices, three per triangle
    std::vector<ElementBc> bcs;
    detail::Layer G, H;
    std::vector<detail::NearCluster> clusters;
  };
  std::map<int, KeptGroup> kept;
  std::vector<int> kept_primary;  // the layout the kept clusters number their unknowns in
  int kept_size = -1;

  void CompressScene();
  Eigen::VectorXd Guess(const Mesh& mesh, const Layout& L) const;
  void Keep(const Mesh& mesh, const Layout& L, const Eigen::VectorXd& x);
};

void CompressedStep::Impl::CompressScene() {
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

bool SameBc(const ElementBc& a, const ElementBc& b) {
  return a.type == b.type && a.value == b.value && a.electrode == b.electrode;
}

// The vertices of the triangles `rows`, three per triangle, and their conditions.
std::vector<Vec3> CornersOf(const Mesh& mesh, const std::vector<int>& rows) {
  std::vector<Vec3> out;
  out.reserve(3 * rows.size());
  for (int m : rows)
    for (int v : mesh.triangles[m].v) out.push_back(mesh.vertices[v]);
  return out;
}
std::vector<ElementBc> BcsOf(const Mesh& mesh, const std::vector<int>& rows) {
  std::vector<ElementBc> out;
  out.reserve(rows.size());
  for (int m : rows) out.push_back(mesh.triangles[m].bc);
  return out;
}

// Whether `now` is `then` moved rigidly, to `tolerance` [m]: the motion from the frames of the
// first triangle's corners, every corner checked.
bool MovedRigidly(const std::vector<Vec3>& then, const std::vector<Vec3>& now, double tolerance) {
  if (then.size() != now.size() || then.size() < 3) return false;
  const auto frame = [](const Vec3& a, const Vec3& b, const Vec3& c) {
    Eigen::Matrix3d F;
    F.col(0) = (b - a).normalized();
    F.col(1) = ((c - a) - (c - a).dot(F.col(0)) * F.col(0)).normalized();
    F.col(2) = F.col(0).cross(F.col(1));
    return F;
  };
  const Eigen::Matrix3d R =
      frame(now[0], now[1], now[2]) * frame(then[0], then[1], then[2]).transpose();
  const Vec3 t = now[0] - R * then[0];
  for (std::size_t k = 0; k < then.size(); ++k)
    if (!((R * then[k] + t - now[k]).norm() <= tolerance)) return false;
  return true;
}
}  // namespace

// The last step's unknowns where they mean the same now: the scene's (numbered first in every
// combined layout) and C (last); each robot triangle's from the last step's nearest triangle of
// its kind (the robot moves a little between steps and its triangulation may change).
Eigen::VectorXd CompressedStep::Impl::Guess(const Mesh& mesh, const Layout& L) const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(L.size);
  if (last.size() == 0) return x;
  x.head(scene_unknowns) = last.head(scene_unknowns);
  if (L.constant >= 0 && last_constant >= 0) x(L.constant) = last(last_constant);
  if (last_robot.empty()) return x;
  // The same triangulation (count and kinds): by index.
  bool same = static_cast<int>(last_robot.size()) == mesh.size() - s0;
  for (int m = s0; same && m < mesh.size(); ++m)
    same = last_robot[m - s0].kind == KindOf(mesh.triangles[m]);
  if (same) {
    for (int m = s0; m < mesh.size(); ++m) x(L.primary[m]) = last_robot[m - s0].value;
    return x;
  }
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

void CompressedStep::Impl::Keep(const Mesh& mesh, const Layout& L, const Eigen::VectorXd& x) {
  last = x;
  last_constant = L.constant;
  last_robot.clear();
  for (int m = s0; m < mesh.size(); ++m)
    last_robot.push_back({mesh.FacetOf(m).centroid, KindOf(mesh.triangles[m]), x(L.primary[m])});
}

CompressedStep::CompressedStep(Mesh scene, SolveOptions options, CompressOptions compress,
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

CompressedStep::~CompressedStep() = default;

const Mesh& CompressedStep::combined() const {
  return impl_->combined;
}

Solution CompressedStep::Solve(const Mesh& robot, std::span<const int> rigid, StepStats* stats) {
  Impl& s = *impl_;
  for (const Boundary& b : robot.boundaries)
    if (b.kind != BoundaryKind::kMixed)
      throw InputError("3-D compressed step: the robot's boundary '" + b.name +
                       "' is a floating or transmission body; the step holds robots of "
                       "Dirichlet and Neumann triangles");
  if (!rigid.empty() && static_cast<int>(rigid.size()) != robot.size())
    throw InputError("3-D compressed step: " + std::to_string(rigid.size()) +
                     " rigid groups given for a robot of " + std::to_string(robot.size()) +
                     " triangles (one per triangle, or none)");
  s.combined = s.scene;
  Append(s.combined, robot);
  const Mesh& mesh = s.combined;
  const Layout L = LayoutOf(mesh, s.options);
  StepStats st;
  Eigen::VectorXd x = s.Guess(mesh, L);
  const auto keep = [&] {
    s.Keep(mesh, L, x);
    if (stats) *stats = st;
    return Unpack(mesh, L, x);
  };
  // A fresh compressed solve of the whole mesh (from x), its statistics the step's.
  const auto fresh = [&] {
    const CompressedSystem system(mesh, s.options, s.compress);
    x = system.Solve(x, &st.solve);
    st.compress_s = st.solve.compress_s;
    st.precondition_s = st.solve.precondition_s;
    st.gmres_s = st.solve.solve_s;
    st.robot_bytes = static_cast<double>(st.solve.bytes + st.solve.preconditioner_bytes);
    st.check_residual = st.solve.residual;
  };
  // No robot, or no scene and no rigid groups to keep: a fresh solve of what there is. (With
  // groups and no scene, unbounded water, the step keeps the links as in a scene.)
  if (robot.size() == 0 || (s.s0 == 0 && rigid.empty())) {
    s.kept.clear();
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
  // The robot's triangles by group (-1: those of no rigid group, last), and the columns of each
  // layer that are the robot's (the scene's are the scene layers').
  const auto group_of = [&](int m) { return rigid.empty() ? -1 : rigid[m - s0]; };
  std::map<int, std::vector<int>> rows_of;  // group -> combined triangles
  std::vector<int> rows, q_cols, phi_cols;
  for (int m = s0; m < n; ++m) {
    rows.push_back(m);
    rows_of[group_of(m)].push_back(m);
  }
  for (int m : sys.d.q_cols)
    if (m >= s0) q_cols.push_back(m);
  for (int m : sys.d.phi_cols)
    if (m >= s0) phi_cols.push_back(m);
  const auto in_group = [&](const std::vector<int>& cols, int g, bool inside) {
    std::vector<int> out;
    for (int m : cols)
      if ((group_of(m) == g) == inside) out.push_back(m);
    return out;
  };
  // The kept groups still valid: the same triangles, conditions and layout, moved rigidly.
  const double tolerance = 1e-9 * std::max(robot.Diameter(), 1e-3);
  const bool same_layout = s.kept_size == L.size && s.kept_primary == L.primary;
  for (auto it = s.kept.begin(); it != s.kept.end();) {
    const Impl::KeptGroup& k = it->second;
    const auto r = rows_of.find(it->first);
    bool valid = same_layout && r != rows_of.end() && r->first >= 0 && r->second == k.G.rows;
    if (valid) {
      const std::vector<ElementBc> bcs = BcsOf(mesh, r->second);
      valid = std::equal(bcs.begin(), bcs.end(), k.bcs.begin(), SameBc) &&
              MovedRigidly(k.corners, CornersOf(mesh, r->second), tolerance);
    }
    it = valid ? std::next(it) : s.kept.erase(it);
  }
  auto t0 = std::chrono::steady_clock::now();
  const hmatrix::Options& o = s.compress.hmatrix;
  // Each group's own layers (kept or made now, and kept if the group is rigid) and its rows
  // over the rest of the robot.
  std::vector<detail::Layer> made;  // this step's layers (addresses stable: reserved)
  made.reserve(4 * rows_of.size() + 4);
  std::vector<const detail::Layer*> robot_G, robot_H;
  std::map<int, std::pair<const detail::Layer*, const detail::Layer*>> self;  // group -> G, H
  for (const auto& [g, group_rows] : rows_of) {
    const detail::Layer *Gg = nullptr, *Hg = nullptr;
    if (const auto found = s.kept.find(g); found != s.kept.end()) {
      Gg = &found->second.G;
      Hg = &found->second.H;
      ++st.kept_groups;
    } else {
      detail::Layer G =
          detail::CompressLayer(facets, group_rows, nullptr, in_group(q_cols, g, true), false, o);
      detail::Layer H = detail::CompressLayer(facets, group_rows, G.row_tree,
                                              in_group(phi_cols, g, true), true, o);
      if (g >= 0) {
        Impl::KeptGroup& k = s.kept[g];
        k = {};
        k.corners = CornersOf(mesh, group_rows);
        k.bcs = BcsOf(mesh, group_rows);
        k.G = std::move(G);
        k.H = std::move(H);
        Gg = &k.G;
        Hg = &k.H;
      } else {
        made.push_back(std::move(G));
        Gg = &made.back();
        made.push_back(std::move(H));
        Hg = &made.back();
      }
    }
    self[g] = {Gg, Hg};
    robot_G.push_back(Gg);
    robot_H.push_back(Hg);
    if (rows_of.size() > 1) {  // the group's rows over the other groups' columns
      made.push_back(
          detail::CompressLayer(facets, group_rows, nullptr, in_group(q_cols, g, false), false, o));
      robot_G.push_back(&made.back());
      made.push_back(detail::CompressLayer(facets, group_rows, made.back().row_tree,
                                           in_group(phi_cols, g, false), true, o));
      robot_H.push_back(&made.back());
    }
  }
  // The coupling with the scene, over a tree of all the robot's rows.
  if (s0 > 0) {
    made.push_back(detail::CompressLayer(facets, rows, nullptr, s.G_ss.cols, false, o));
    const detail::Layer& G_rs = made.back();
    made.push_back(detail::CompressLayer(facets, rows, G_rs.row_tree, s.H_ss.cols, true, o));
    const detail::Layer& H_rs = made.back();
    made.push_back(detail::CompressLayer(facets, s.G_ss.rows, s.G_ss.row_tree, q_cols, false, o));
    const detail::Layer& G_sr = made.back();
    made.push_back(detail::CompressLayer(facets, s.H_ss.rows, s.G_ss.row_tree, phi_cols, true, o));
    const detail::Layer& H_sr = made.back();
    sys.G = {&s.G_ss, &G_sr, &G_rs};
    sys.H = {&s.H_ss, &H_sr, &H_rs};
  }
  sys.G.insert(sys.G.end(), robot_G.begin(), robot_G.end());
  sys.H.insert(sys.H.end(), robot_H.begin(), robot_H.end());
  sys.G_inside = {&s.G_ss};  // the transmission bodies are the scene's
  sys.H_inside = {&s.H_ss};
  sys.FormRhs(facets, s.options);
  st.compress_s = Seconds(t0);

  t0 = std::chrono::steady_clock::now();
  const detail::Globals globals = detail::Globals::Of(L);
  const int ng = static_cast<int>(globals.which.size());
  if (s0 > 0 && s.scene_globals != ng) {
    s.scene_clusters =
        detail::FactorClusters(mesh, L, globals, s.G_ss, s.H_ss, s.compress.precondition_size);
    s.scene_globals = ng;
    s.scene_bytes = static_cast<double>((s.G_ss.h ? s.G_ss.h->Bytes() : 0) +
                                        (s.H_ss.h ? s.H_ss.h->Bytes() : 0));
    for (const detail::NearCluster& c : s.scene_clusters) s.scene_bytes += c.Bytes();
  }
  // Each group's preconditioner blocks: a rigid group's kept with its layers (the layout the
  // same), the others' made now.
  std::vector<detail::NearCluster> robot_clusters;
  std::vector<const detail::NearCluster*> clusters;
  for (const detail::NearCluster& c : s.scene_clusters) clusters.push_back(&c);
  for (const auto& [g, group_rows] : rows_of) {
    if (const auto k = s.kept.find(g); k != s.kept.end()) {
      if (k->second.clusters.empty())
        k->second.clusters = detail::FactorClusters(mesh, L, globals, k->second.G, k->second.H,
                                                    s.compress.precondition_size);
      for (const detail::NearCluster& c : k->second.clusters) clusters.push_back(&c);
      continue;
    }
    std::vector<detail::NearCluster> made_here = detail::FactorClusters(
        mesh, L, globals, *self.at(g).first, *self.at(g).second, s.compress.precondition_size);
    for (detail::NearCluster& c : made_here) robot_clusters.push_back(std::move(c));
  }
  for (const detail::NearCluster& c : robot_clusters) clusters.push_back(&c);
  s.kept_primary = L.primary;
  s.kept_size = L.size;
  const detail::NearPreconditioner P(std::move(clusters), mesh, L, facets, globals);
  st.precondition_s = Seconds(t0);
  // Memory: the scene's layers and clusters (kept) and the robot's (kept or the step's).
  CompressedStats& cs = st.solve;
  std::size_t robot_bytes = 0, robot_cluster_bytes = 0;
  std::vector<const detail::Layer*> layers = {&s.G_ss, &s.H_ss};
  for (const detail::Layer& l : made) layers.push_back(&l);
  for (const auto& [g, kg] : s.kept) {
    layers.push_back(&kg.G);
    layers.push_back(&kg.H);
    for (const detail::NearCluster& c : kg.clusters) robot_cluster_bytes += c.Bytes();
  }
  for (const detail::Layer* l : layers) {
    if (!l->h) continue;
    cs.bytes += l->h->Bytes();
    if (l != &s.G_ss && l != &s.H_ss) robot_bytes += l->h->Bytes();
    cs.max_rank = std::max(cs.max_rank, l->h->MaxRank());
  }
  for (const detail::NearCluster& c : s.scene_clusters) cs.preconditioner_bytes += c.Bytes();
  for (const detail::NearCluster& c : robot_clusters) robot_cluster_bytes += c.Bytes();
  cs.preconditioner_bytes += robot_cluster_bytes;
  robot_bytes += robot_cluster_bytes;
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
    s.kept.clear();
    x = Eigen::VectorXd::Zero(L.size);
    fresh();
  }
  return keep();
}

}  // namespace efish::bem3d
