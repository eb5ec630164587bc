#include "efish/electric/robot3d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "efish/core/error.h"

namespace efish {

namespace {

double Cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// The smallest angle of the triangle abc [rad].
double MinAngle(const Vec2& a, const Vec2& b, const Vec2& c) {
  auto angle = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    const Vec2 u = q - p, v = r - p;
    return std::atan2(std::abs(Cross(u, v)), u.dot(v));
  };
  return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)});
}

// Ear clipping of a simple counter-clockwise polygon, taking at each step the ear whose smallest
// angle is largest (fewer slivers). Returns index triples, counter-clockwise.
std::vector<std::array<int, 3>> Triangulate(const std::vector<Vec2>& p) {
  std::vector<int> left(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) left[i] = static_cast<int>(i);
  std::vector<std::array<int, 3>> out;
  while (left.size() > 3) {
    const int n = static_cast<int>(left.size());
    int best = -1;
    double best_angle = -1.0;
    for (int k = 0; k < n; ++k) {
      const int a = left[(k + n - 1) % n], b = left[k], c = left[(k + 1) % n];
      if (Cross(p[b] - p[a], p[c] - p[b]) <= 0) continue;  // reflex (or flat): not an ear
      bool empty = true;
      for (int j = 0; j < n && empty; ++j) {
        const int v = left[j];
        if (v == a || v == b || v == c) continue;
        const bool inside = Cross(p[b] - p[a], p[v] - p[a]) >= 0 &&
                            Cross(p[c] - p[b], p[v] - p[b]) >= 0 &&
                            Cross(p[a] - p[c], p[v] - p[c]) >= 0;
        empty = !inside;
      }
      if (!empty) continue;
      const double q = MinAngle(p[a], p[b], p[c]);
      if (q > best_angle) {
        best_angle = q;
        best = k;
      }
    }
    if (best < 0) throw InternalError("robot cap: no ear found (the outline is not simple)");
    out.push_back({left[(best + n - 1) % n], left[best], left[(best + 1) % n]});
    left.erase(left.begin() + best);
  }
  out.push_back({left[0], left[1], left[2]});
  return out;
}

}  // namespace

bem3d::Mesh BuildRobotMesh3(const RobotGeometry& g, const Pose2& nose,
                            const std::array<double, 2>& joints, double zc, const Meshing3& m) {
  const double h = m.robot_element_m;
  if (!(h > 0)) throw InputError("3-D robot mesh: the element size must be positive");
  RobotGeometry geometry = g;
  geometry.arc_segment_m = std::min(g.arc_segment_m, h);
  const TaggedPolygon outline = RobotOutline(geometry, nose, joints);
  // The outline cut into pieces of at most h, each with its segment's tag.
  std::vector<Vec2> P;
  std::vector<int> tag;
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const Vec2 a = outline.Start(i), b = outline.End(i);
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / h - 1e-9)));
    for (int k = 0; k < n; ++k) {
      P.push_back(a + (b - a) * (double(k) / n));
      tag.push_back(outline.tags[i]);
    }
  }
  // Heights: the body's bottom to top, with every electrode's edges as levels.
  std::set<double> breaks = {-0.5 * g.height_m, 0.5 * g.height_m};
  for (const auto& e : g.electrodes) {
    if (!(e.size_m < g.height_m))
      throw InputError("3-D robot mesh: an electrode must be smaller than the body's height");
    breaks.insert(-0.5 * e.size_m);
    breaks.insert(0.5 * e.size_m);
  }
  std::vector<double> z;
  for (auto it = breaks.begin(); std::next(it) != breaks.end(); ++it) {
    const double lo = *it, hi = *std::next(it);
    const int n = std::max(1, static_cast<int>(std::ceil((hi - lo) / h - 1e-9)));
    for (int k = 0; k < n; ++k) z.push_back(lo + (hi - lo) * k / n);
  }
  z.push_back(0.5 * g.height_m);
  const int np = static_cast<int>(P.size()), nz = static_cast<int>(z.size());
  bem3d::Mesh mesh;
  for (int j = 0; j < nz; ++j)
    for (int k = 0; k < np; ++k) mesh.vertices.push_back(Vec3(P[k].x(), P[k].y(), zc + z[j]));
  auto id = [np](int k, int j) { return j * np + (k % np); };
  mesh.boundaries.push_back({"robot", bem3d::BoundaryKind::kMixed, 1.0, false, 0, 0});
  // Normals out of the water: into the body.
  auto add = [&](int a, int b, int c, const Vec3& inward, const bem3d::ElementBc& bc) {
    bem3d::Triangle t{{a, b, c}, 0, bc};
    const Vec3 n = (mesh.vertices[b] - mesh.vertices[a]).cross(mesh.vertices[c] - mesh.vertices[a]);
    if (n.dot(inward) < 0) std::swap(t.v[1], t.v[2]);
    mesh.triangles.push_back(t);
  };
  const bem3d::ElementBc skin{bem3d::Bc::kNeumann, 0.0, -1};
  for (int k = 0; k < np; ++k) {
    const Vec2 d = P[(k + 1) % np] - P[k];
    const Vec3 inward(-d.y(), d.x(), 0.0);  // the polygon runs counter-clockwise
    const int t = tag[k];
    for (int j = 0; j + 1 < nz; ++j) {
      bem3d::ElementBc bc = skin;
      if (t != kSkinTag) {
        const auto& e = g.electrodes[t - 1];
        const double mid = 0.5 * (z[j] + z[j + 1]);
        if (std::abs(mid) < 0.5 * e.size_m) bc = {bem3d::Bc::kDirichlet, e.potential_V, t - 1};
      }
      add(id(k, j), id(k + 1, j), id(k + 1, j + 1), inward, bc);
      add(id(k, j), id(k + 1, j + 1), id(k, j + 1), inward, bc);
    }
  }
  for (const auto& tri : Triangulate(P)) {
    add(id(tri[0], 0), id(tri[1], 0), id(tri[2], 0), Vec3(0, 0, 1), skin);  // bottom: up
    add(id(tri[0], nz - 1), id(tri[1], nz - 1), id(tri[2], nz - 1), Vec3(0, 0, -1), skin);
  }
  mesh.boundaries[0].count = mesh.size();
  return mesh;
}

}  // namespace efish
