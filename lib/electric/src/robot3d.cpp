#include "efish/electric/robot3d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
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

// Ear clipping of a simple counter-clockwise polygon without collinear vertices, taking at each
// step the ear whose smallest angle is largest (fewer slivers).
std::vector<std::array<int, 3>> EarClip(const std::vector<Vec2>& p, std::vector<int> left) {
  std::vector<std::array<int, 3>> out;
  while (left.size() > 3) {
    const int n = static_cast<int>(left.size());
    int best = -1;
    double best_angle = -1.0;
    for (int k = 0; k < n; ++k) {
      const int a = left[(k + n - 1) % n], b = left[k], c = left[(k + 1) % n];
      if (Cross(p[b] - p[a], p[c] - p[b]) <= 0) continue;  // reflex: not an ear
      bool empty = true;
      for (int j = 0; j < n && empty; ++j) {
        const int v = left[j];
        if (v == a || v == b || v == c) continue;
        empty = !(Cross(p[b] - p[a], p[v] - p[a]) >= 0 && Cross(p[c] - p[b], p[v] - p[b]) >= 0 &&
                  Cross(p[a] - p[c], p[v] - p[c]) >= 0);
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

// Triangulates a simple counter-clockwise polygon whose straight runs carry many collinear
// vertices (the outline cut into element-sized pieces). Ear clipping may leave a degenerate
// triangle (a, b, c) with b on the segment ac; it is removed by splitting the triangle across ac,
// (c, a, d), at b into (a, b, d) and (b, c, d), which keeps the triangulation conforming.
std::vector<std::array<int, 3>> Triangulate(const std::vector<Vec2>& p) {
  std::vector<int> all(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) all[i] = static_cast<int>(i);
  std::vector<std::array<int, 3>> t = EarClip(p, all);
  auto degenerate = [&](const std::array<int, 3>& x) {
    const Vec2 u = p[x[1]] - p[x[0]], v = p[x[2]] - p[x[0]];
    return std::abs(Cross(u, v)) <= 1e-12 * u.norm() * v.norm();
  };
  for (int guard = 0; guard < 100000; ++guard) {
    std::size_t bad = 0;
    while (bad < t.size() && !degenerate(t[bad])) ++bad;
    if (bad == t.size()) return t;
    // The vertex between the other two.
    std::array<int, 3> d = t[bad];
    int mid = 0;
    for (int k = 0; k < 3; ++k) {
      const Vec2 a = p[d[(k + 1) % 3]], c = p[d[(k + 2) % 3]], b = p[d[k]];
      if ((b - a).dot(c - b) >= 0) mid = k;
    }
    const int b = d[mid], a = d[(mid + 1) % 3], c = d[(mid + 2) % 3];
    t.erase(t.begin() + static_cast<long>(bad));
    bool split = false;
    for (std::size_t i = 0; i < t.size() && !split; ++i) {
      for (int k = 0; k < 3; ++k) {
        const int x = t[i][k], y = t[i][(k + 1) % 3], z = t[i][(k + 2) % 3];
        if ((x == a && y == c) || (x == c && y == a)) {
          t[i] = {x, b, z};
          t.push_back({b, y, z});
          split = true;
          break;
        }
      }
    }
    if (!split) throw InternalError("robot cap: a degenerate triangle on the outline");
  }
  throw InternalError("robot cap: triangulation did not finish");
}

// Refines a planar triangulation until no edge is longer than h: the longest edge over h is
// bisected in both triangles that share it (so the mesh stays conforming; boundary edges no
// longer than h are never split). New vertices are appended to p.
void RefineToSize(std::vector<Vec2>& p, std::vector<std::array<int, 3>>& tris, double h) {
  auto key = [](int a, int b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
  for (int guard = 0; guard < 1000000; ++guard) {
    // The longest edge of all (deterministic: the first of the longest).
    double longest = h * (1 + 1e-9);
    std::pair<int, int> edge{-1, -1};
    for (const auto& t : tris) {
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        const double len = (p[a] - p[b]).norm();
        if (len > longest) {
          longest = len;
          edge = key(a, b);
        }
      }
    }
    if (edge.first < 0) return;
    const int m = static_cast<int>(p.size());
    p.push_back(0.5 * (p[edge.first] + p[edge.second]));
    std::vector<std::array<int, 3>> next;
    for (const auto& t : tris) {
      int k = 0;
      for (; k < 3; ++k)
        if (key(t[k], t[(k + 1) % 3]) == edge) break;
      if (k == 3) {
        next.push_back(t);
        continue;
      }
      const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
      next.push_back({a, m, c});
      next.push_back({m, b, c});
    }
    tris.swap(next);
  }
  throw InternalError("robot cap: refinement did not finish");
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
  // The caps: the outline triangulated, then refined to the element size inside (the outline's
  // own pieces are already no longer than h); top and bottom share the triangulation.
  std::vector<Vec2> cap = P;
  std::vector<std::array<int, 3>> tris = Triangulate(P);
  RefineToSize(cap, tris, h);
  std::vector<int> bottom(cap.size()), top(cap.size());
  for (std::size_t k = 0; k < cap.size(); ++k) {
    if (static_cast<int>(k) < np) {
      bottom[k] = id(static_cast<int>(k), 0);
      top[k] = id(static_cast<int>(k), nz - 1);
    } else {
      bottom[k] = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(Vec3(cap[k].x(), cap[k].y(), zc + z.front()));
      top[k] = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(Vec3(cap[k].x(), cap[k].y(), zc + z.back()));
    }
  }
  for (const auto& tri : tris) {
    add(bottom[tri[0]], bottom[tri[1]], bottom[tri[2]], Vec3(0, 0, 1), skin);  // into the body: up
    add(top[tri[0]], top[tri[1]], top[tri[2]], Vec3(0, 0, -1), skin);
  }
  mesh.boundaries[0].count = mesh.size();
  return mesh;
}

}  // namespace efish
