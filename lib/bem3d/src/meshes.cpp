#include "efish/bem3d/meshes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "efish/core/error.h"

namespace efish::bem3d {

int AddRingSurface(Mesh& mesh, const RingSurface& s) {
  if (s.rings < 2) throw InputError(s.name + ": a ring surface needs at least 2 rings");
  // The parameter grid: the rims split [0, pi]; each piece gets about rings * length / pi steps.
  std::vector<double> breaks = {0.0};
  for (double t : s.rims) {
    if (!(t > 0.0 && t < kPi))
      throw InputError(s.name + ": a rim must lie strictly between the poles");
    breaks.push_back(t);
  }
  breaks.push_back(kPi);
  std::sort(breaks.begin(), breaks.end());
  std::vector<double> t = {0.0};
  for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double len = breaks[i + 1] - breaks[i];
    const int steps = std::max(1, static_cast<int>(std::ceil(s.rings * len / kPi - 1e-9)));
    for (int k = 1; k <= steps; ++k) t.push_back(breaks[i] + len * k / steps);
  }
  // Mean meridian step (arc length), for the ring sizes.
  double meridian = 0.0;
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    meridian += std::hypot(s.r(t[k + 1]) - s.r(t[k]), s.z(t[k + 1]) - s.z(t[k]));
  }
  const double h = meridian / (t.size() - 1);
  // Ring vertices (a pole is one vertex).
  std::vector<std::vector<int>> ring(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    const bool pole = k == 0 || k + 1 == t.size();
    const int count =
        pole ? 1 : std::max(3, static_cast<int>(std::lround(2 * kPi * s.r(t[k]) / h)));
    for (int i = 0; i < count; ++i) {
      const double phi = 2 * kPi * i / count;
      const double r = pole ? 0.0 : s.r(t[k]);
      ring[k].push_back(static_cast<int>(mesh.vertices.size()));
      mesh.vertices.push_back(s.center + Vec3(r * std::cos(phi), r * std::sin(phi), s.z(t[k])));
    }
  }
  const int index = static_cast<int>(mesh.boundaries.size());
  Boundary b{s.name, s.kind, s.conductivity_ratio, s.water_inside, mesh.size(), 0};
  auto add = [&](int a, int c, int d) {
    Triangle tri{{a, c, d}, index, {}};
    const Vec3 p0 = mesh.vertices[a], p1 = mesh.vertices[c], p2 = mesh.vertices[d];
    const Vec3 centroid = (p0 + p1 + p2) / 3.0;
    // Normals out of the water: away from the axis-centre for a tank, toward it for a body.
    const Vec3 n = (p1 - p0).cross(p2 - p0);
    Vec3 out = centroid - s.center;
    if ((n.dot(out) > 0) != s.water_inside) std::swap(tri.v[1], tri.v[2]);
    const Vec3 dir = out.normalized();
    const double polar = std::acos(std::clamp(dir.z(), -1.0, 1.0));
    tri.bc = s.bc ? s.bc(dir, polar) : ElementBc{};
    mesh.triangles.push_back(tri);
  };
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    const std::vector<int>& A = ring[k];
    const std::vector<int>& B = ring[k + 1];
    const int na = static_cast<int>(A.size()), nb = static_cast<int>(B.size());
    if (na == 1) {  // the first pole: a fan
      for (int j = 0; j < nb; ++j) add(A[0], B[(j + 1) % nb], B[j]);
      continue;
    }
    if (nb == 1) {  // the last pole
      for (int i = 0; i < na; ++i) add(A[i], A[(i + 1) % na], B[0]);
      continue;
    }
    // A zipper: advance on the ring whose next vertex comes first in azimuth.
    for (int i = 0, j = 0; i < na || j < nb;) {
      const bool advance_a = j == nb || (i < na && double(i + 1) / na < double(j + 1) / nb);
      if (advance_a) {
        add(A[i], A[(i + 1) % na], B[j % nb]);
        ++i;
      } else {
        add(A[i % na], B[(j + 1) % nb], B[j]);
        ++j;
      }
    }
  }
  b.count = mesh.size() - b.first;
  mesh.boundaries.push_back(b);
  return index;
}

std::vector<double> GradedAxis(double lo, double hi, double focus, double h, double h_focus,
                               double growth) {
  if (!(hi > lo) || !(h > 0)) throw InputError("box: need hi > lo and a positive element size");
  const double len = hi - lo;
  if (!(h_focus > 0) || h_focus >= h) {  // uniform
    const int n = std::max(1, static_cast<int>(std::ceil(len / h - 1e-9)));
    std::vector<double> x(n + 1);
    for (int i = 0; i <= n; ++i) x[i] = lo + len * i / n;
    return x;
  }
  // March from the focus (clamped into the box) to each end with sizes h_focus (1 + growth d)
  // (capped at h), then stretch each side so that it ends exactly at the wall. Both sizes scale
  // together under refinement, so the whole axis refines.
  const double f = std::clamp(focus, lo, hi);
  auto march = [&](double end) {
    std::vector<double> d = {0.0};
    const double span = std::abs(end - f);
    while (d.back() < span - 1e-12) {
      const double step = std::min(h, h_focus * (1 + growth * d.back()));
      d.push_back(d.back() + step);
    }
    if (d.size() > 2 && d.back() - span > 0.5 * (d.back() - d[d.size() - 2])) d.pop_back();
    for (double& v : d) v *= span / std::max(d.back(), 1e-300);
    return d;
  };
  std::vector<double> x;
  if (f > lo) {
    const auto d = march(lo);
    for (std::size_t i = d.size(); i-- > 1;) x.push_back(f - d[i]);
  }
  x.push_back(f);
  if (f < hi) {
    const auto d = march(hi);
    for (std::size_t i = 1; i < d.size(); ++i) x.push_back(f + d[i]);
  }
  x.front() = lo;
  x.back() = hi;
  return x;
}

namespace {

// Distance from c along azimuth t to the star-shaped polygon `poly` (vertices in order).
double RayToPolygon(const Vec2& c, double t, const std::vector<Vec2>& poly) {
  const Vec2 d(std::cos(t), std::sin(t));
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Vec2 p = poly[k] - c, e = poly[(k + 1) % poly.size()] - poly[k];
    const double det = d.x() * (-e.y()) - d.y() * (-e.x());
    if (std::abs(det) < 1e-300) continue;
    // c + r d = poly[k] + s e
    const double r = (p.x() * (-e.y()) - p.y() * (-e.x())) / det;
    const double sv = (d.x() * p.y() - d.y() * p.x()) / det;
    if (r > 0 && sv >= -1e-12 && sv <= 1 + 1e-12) best = std::min(best, r);
  }
  return best;
}

}  // namespace

AnnulusMesh MeshAnnulus(const std::vector<Vec2>& poly, const Vec2& center, double radius,
                        double element_m, int min_rays, const std::string& what) {
  const std::string cannot_cut =
      what + " cannot be cut for the 3-D mesh (change electric.mesh_3d's element sizes)";
  const std::string cannot =
      what + " cannot be joined to it for the 3-D mesh (change electric.mesh_3d's element sizes)";
  for (std::size_t k = 0; k < poly.size(); ++k) {  // star-shaped about the centre
    const Vec2 p = poly[k] - center, q = poly[(k + 1) % poly.size()] - center;
    if (!(p.x() * q.y() - p.y() * q.x() > 0)) throw InputError(cannot_cut);
  }
  AnnulusMesh out;
  const int ring = std::max(min_rays, static_cast<int>(std::ceil(2 * kPi * radius / element_m)));
  double gap = 0.0;
  for (const Vec2& p : poly) gap = std::max(gap, (p - center).norm() - radius);
  const int layers = std::max(1, static_cast<int>(std::lround(gap / element_m)));
  out.layers = layers;
  // The rays of every ring: the even ones plus one through each loop vertex (even ones too
  // close to a vertex are dropped), so that all rings are nested along the same rays.
  std::vector<std::pair<double, int>> corner_of;  // (azimuth, loop index), by azimuth
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const double t = std::atan2(poly[k].y() - center.y(), poly[k].x() - center.x());
    corner_of.push_back({t < 0 ? t + 2 * kPi : t, static_cast<int>(k)});
  }
  std::sort(corner_of.begin(), corner_of.end());
  std::vector<double> corners;
  for (const auto& c : corner_of) corners.push_back(c.first);
  std::vector<double>& azimuths = out.azimuths;
  azimuths = corners;
  for (int k = 0; k < ring; ++k) {
    const double t = 2 * kPi * k / ring;
    bool near = false;
    for (double corner : corners) {
      const double d = std::abs(t - corner);
      near = near || std::min(d, 2 * kPi - d) < 0.3 * 2 * kPi / ring;
    }
    if (!near) azimuths.push_back(t);
  }
  std::sort(azimuths.begin(), azimuths.end());
  const int n = static_cast<int>(azimuths.size());
  for (int layer = 0; layer < layers; ++layer) {
    const double f = static_cast<double>(layer) / layers;
    for (double t : azimuths) {
      const double r = layer == 0 ? radius : radius + f * (RayToPolygon(center, t, poly) - radius);
      out.points.push_back(Vec2(center.x() + r * std::cos(t), center.y() + r * std::sin(t)));
    }
  }
  auto at = [&](int i) { return i >= 0 ? out.points[i] : poly[-1 - i]; };
  auto clockwise = [&](int p, int q, int r) {
    const Vec2 a = at(p), e1 = at(q) - a, e2 = at(r) - a;
    return e1.x() * e2.y() - e1.y() * e2.x() < 0;
  };
  // Rings on the same rays: each pair of rays and of rings bounds a simple quadrilateral (the
  // inner ring nearer the centre on both rays); split it by the diagonal that keeps both
  // triangles turning the same way.
  auto id = [n](int layer, int k) { return layer * n + (k % n); };
  for (int layer = 0; layer + 1 < layers; ++layer) {
    for (int k = 0; k < n; ++k) {
      const int a0 = id(layer, k), a1 = id(layer, k + 1);
      const int b0 = id(layer + 1, k), b1 = id(layer + 1, k + 1);
      if (clockwise(a0, a1, b1) && clockwise(a0, b1, b0)) {
        out.triangles.push_back({a0, a1, b1});
        out.triangles.push_back({a0, b1, b0});
      } else if (clockwise(a0, a1, b0) && clockwise(a1, b1, b0)) {
        out.triangles.push_back({a0, a1, b0});
        out.triangles.push_back({a1, b1, b0});
      } else {
        throw InputError(cannot);
      }
    }
  }
  // The outer ring to the loop, one loop edge at a time: the ring's vertices between the edge's
  // two corner rays are fanned to its ends.
  std::vector<int> corner_at;  // ray index of each corner, in azimuth order
  for (double t : corners)
    corner_at.push_back(
        static_cast<int>(std::lower_bound(azimuths.begin(), azimuths.end(), t) - azimuths.begin()));
  const int nc = static_cast<int>(corner_at.size());
  for (int q = 0; q < nc; ++q) {
    const int k0 = corner_at[q], k1 = corner_at[(q + 1) % nc];
    const int span = ((k1 - k0) % n + n) % n;
    const int B0 = -1 - corner_of[q].second, B1 = -1 - corner_of[(q + 1) % nc].second;
    auto a = [&](int i) { return id(layers - 1, k0 + i); };
    bool done = false;
    for (int step = 0; step <= span && !done; ++step) {  // split nearest the middle first
      const int split = span / 2 + (step % 2 ? (step + 1) / 2 : -(step / 2));
      if (split < 0 || split > span) continue;
      bool ok = clockwise(a(split), B1, B0);
      for (int i = 0; i < span && ok; ++i) ok = clockwise(a(i), a(i + 1), i < split ? B0 : B1);
      if (!ok) continue;
      for (int i = 0; i < span; ++i) out.triangles.push_back({a(i), a(i + 1), i < split ? B0 : B1});
      out.triangles.push_back({a(split), B1, B0});
      done = true;
    }
    if (!done) throw InputError(cannot);
  }
  return out;
}

int AddBox(Mesh& mesh, const BoxSurface& box) {
  std::array<std::vector<double>, 3> axis;
  for (int a = 0; a < 3; ++a) {
    axis[a] = GradedAxis(box.lo[a], box.hi[a], box.focus[a], box.element_m, box.focus_element_m,
                         box.growth);
  }
  const int index = static_cast<int>(mesh.boundaries.size());
  Boundary b{box.name, BoundaryKind::kMixed, 1.0, box.water_inside, mesh.size(), 0};
  // Surface grid points, shared between faces: (i, j, k) -> vertex.
  std::map<std::array<int, 3>, int> ids;
  auto vertex = [&](std::array<int, 3> ijk) {
    auto it = ids.find(ijk);
    if (it != ids.end()) return it->second;
    const int id = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back(Vec3(axis[0][ijk[0]], axis[1][ijk[1]], axis[2][ijk[2]]));
    ids.emplace(ijk, id);
    return id;
  };
  // The floor and lid cells (i, j) taken out for the columns: cell -> column.
  const int nx = static_cast<int>(axis[0].size()) - 1, ny = static_cast<int>(axis[1].size()) - 1;
  std::map<std::pair<int, int>, int> taken;
  if (!box.columns.empty() && !box.water_inside)
    throw InputError(box.name + ": columns need the water inside the box");
  for (std::size_t c = 0; c < box.columns.size(); ++c) {
    const BoxSurface::Column& col = box.columns[c];
    if (!(col.radius > 0 && col.element_m > 0))
      throw InputError(col.name + ": a column needs a positive radius and element size");
    const double reach = col.radius + 0.5 * col.element_m;
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < ny; ++j) {
        const double dx =
            std::max({axis[0][i] - col.center.x(), 0.0, col.center.x() - axis[0][i + 1]});
        const double dy =
            std::max({axis[1][j] - col.center.y(), 0.0, col.center.y() - axis[1][j + 1]});
        if (std::hypot(dx, dy) >= reach) continue;
        if (i == 0 || j == 0 || i + 1 == nx || j + 1 == ny)
          throw InputError(col.name +
                           ": too close to the tank's wall for the 3-D mesh (keep one "
                           "tank element between them)");
        for (int di = -1; di <= 1; ++di)
          for (int dj = -1; dj <= 1; ++dj) {
            auto it = taken.find({i + di, j + dj});
            if (it != taken.end() && it->second != static_cast<int>(c))
              throw InputError(col.name + ": too close to " + box.columns[it->second].name +
                               " for the 3-D mesh (keep one tank element between them)");
          }
        taken[{i, j}] = static_cast<int>(c);
      }
    }
  }
  std::vector<Triangle> tank;  // the tank's triangles (the columns' sides follow them)
  auto add_tank = [&](const std::array<int, 3>& tri, const Vec3& outward) {
    Triangle t{tri, index, {}};
    const Vec3 p0 = mesh.vertices[tri[0]], p1 = mesh.vertices[tri[1]], p2 = mesh.vertices[tri[2]];
    const bool faces_out = (p1 - p0).cross(p2 - p0).dot(outward) > 0;
    if (faces_out != box.water_inside) std::swap(t.v[1], t.v[2]);
    t.bc = box.bc ? box.bc((p0 + p1 + p2) / 3.0, outward) : ElementBc{};
    tank.push_back(t);
  };
  for (int a = 0; a < 3; ++a) {  // the face's normal axis
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const int fixed = side ? static_cast<int>(axis[a].size()) - 1 : 0;
      Vec3 outward = Vec3::Zero();
      outward[a] = side ? 1.0 : -1.0;
      for (std::size_t i = 0; i + 1 < axis[u].size(); ++i) {
        for (std::size_t j = 0; j + 1 < axis[v].size(); ++j) {
          if (a == 2 && taken.count({static_cast<int>(i), static_cast<int>(j)})) continue;
          std::array<int, 3> c[4];
          const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
          for (int k = 0; k < 4; ++k) {
            c[k][a] = fixed;
            c[k][u] = static_cast<int>(i) + di[k];
            c[k][v] = static_cast<int>(j) + dj[k];
          }
          const int q[4] = {vertex(c[0]), vertex(c[1]), vertex(c[2]), vertex(c[3])};
          add_tank({q[0], q[1], q[2]}, outward);
          add_tank({q[0], q[2], q[3]}, outward);
        }
      }
    }
  }
  // Each column: its rim rings on the floor and the lid, the rings across the gap to the
  // staircase of taken cells, and its side.
  std::vector<std::vector<Triangle>> sides(box.columns.size());
  const int nz = static_cast<int>(axis[2].size()) - 1;
  for (std::size_t c = 0; c < box.columns.size(); ++c) {
    const BoxSurface::Column& col = box.columns[c];
    const double height = box.hi.z() - box.lo.z();
    const int levels = std::max(1, static_cast<int>(std::ceil(height / col.element_m - 1e-9)));
    // The staircase: the edges of taken cells that border kept ones, as one loop of grid
    // points (i, j).
    std::map<std::pair<int, int>, std::pair<int, int>> next;
    for (const auto& [cell, owner] : taken) {
      if (owner != static_cast<int>(c)) continue;
      const auto [i, j] = cell;
      const std::pair<int, int> corner[4] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
      const std::pair<int, int> across[4] = {{i, j - 1}, {i + 1, j}, {i, j + 1}, {i - 1, j}};
      for (int k = 0; k < 4; ++k) {
        if (taken.count(across[k])) continue;
        if (!next.emplace(corner[k], corner[(k + 1) % 4]).second)
          throw InputError(col.name +
                           ": the tank's grid around it cannot be cut for the 3-D "
                           "mesh (change electric.mesh_3d's element sizes)");
      }
    }
    std::vector<std::pair<int, int>> stair = {next.begin()->first};
    while (true) {
      const auto n = next.at(stair.back());
      if (n == stair.front()) break;
      stair.push_back(n);
      if (stair.size() > next.size())
        throw InternalError(col.name + ": the staircase around the column is not one loop");
    }
    if (stair.size() != next.size())
      throw InputError(col.name +
                       ": the tank's grid around it cannot be cut for the 3-D mesh "
                       "(change electric.mesh_3d's element sizes)");
    std::vector<Vec2> poly;
    for (const auto& [i, j] : stair) poly.push_back(Vec2(axis[0][i], axis[1][j]));
    const AnnulusMesh fill = MeshAnnulus(poly, col.center, col.radius, col.element_m, 8,
                                         col.name + ": the tank's grid around it");
    const std::vector<double>& azimuths = fill.azimuths;
    std::array<std::vector<int>, 2> stair_ids;
    for (int side = 0; side < 2; ++side) {
      for (const auto& [i, j] : stair) {
        std::array<int, 3> ijk;
        ijk[0] = i;
        ijk[1] = j;
        ijk[2] = side ? nz : 0;
        stair_ids[side].push_back(vertex(ijk));
      }
    }
    std::array<std::vector<int>, 2> rim;  // the rim's vertex ids on the floor and the lid
    for (int side = 0; side < 2; ++side) {
      const double z = side ? box.hi.z() : box.lo.z();
      const Vec3 outward(0, 0, side ? 1.0 : -1.0);
      const int first = static_cast<int>(mesh.vertices.size());
      for (const Vec2& p : fill.points) mesh.vertices.push_back(Vec3(p.x(), p.y(), z));
      for (std::size_t k = 0; k < azimuths.size(); ++k) rim[side].push_back(first + k);
      auto id = [&](int i) { return i >= 0 ? first + i : stair_ids[side][-1 - i]; };
      for (const auto& t : fill.triangles) add_tank({id(t[0]), id(t[1]), id(t[2])}, outward);
    }
    // The side: `levels` bands of quads between the floor's rim and the lid's.
    const int ring_n = static_cast<int>(azimuths.size());
    std::vector<std::vector<int>> bands = {rim[0]};
    for (int l = 1; l < levels; ++l) {
      const double z = box.lo.z() + height * l / levels;
      std::vector<int> ids_l;
      for (double t : azimuths) {
        ids_l.push_back(static_cast<int>(mesh.vertices.size()));
        mesh.vertices.push_back(Vec3(col.center.x() + col.radius * std::cos(t),
                                     col.center.y() + col.radius * std::sin(t), z));
      }
      bands.push_back(ids_l);
    }
    bands.push_back(rim[1]);
    const int bi = index + 1 + static_cast<int>(c);
    for (int l = 0; l < levels; ++l) {
      for (int k = 0; k < ring_n; ++k) {
        const int q[4] = {bands[l][k], bands[l][(k + 1) % ring_n], bands[l + 1][(k + 1) % ring_n],
                          bands[l + 1][k]};
        for (const auto& tri :
             {std::array<int, 3>{q[0], q[1], q[2]}, std::array<int, 3>{q[0], q[2], q[3]}}) {
          Triangle t{tri, bi, col.bc};
          const Vec3 p0 = mesh.vertices[tri[0]], p1 = mesh.vertices[tri[1]],
                     p2 = mesh.vertices[tri[2]];
          const Vec3 cen = (p0 + p1 + p2) / 3.0;
          const Vec3 in(col.center.x() - cen.x(), col.center.y() - cen.y(), 0.0);
          if ((p1 - p0).cross(p2 - p0).dot(in) < 0) std::swap(t.v[1], t.v[2]);  // into the body
          sides[c].push_back(t);
        }
      }
    }
  }
  mesh.triangles.insert(mesh.triangles.end(), tank.begin(), tank.end());
  b.count = mesh.size() - b.first;
  mesh.boundaries.push_back(b);
  for (std::size_t c = 0; c < box.columns.size(); ++c) {
    const BoxSurface::Column& col = box.columns[c];
    Boundary side{col.name, col.kind, 1.0, false, mesh.size(), 0};
    side.on_tank = true;
    mesh.triangles.insert(mesh.triangles.end(), sides[c].begin(), sides[c].end());
    side.count = mesh.size() - side.first;
    mesh.boundaries.push_back(side);
  }
  return index;
}

int RingsForAccuracy(double accuracy) {
  if (!(accuracy > 0.0 && accuracy < 1.0))
    throw InputError("3-D mesh: the accuracy must lie in (0, 1)");
  return static_cast<int>(std::ceil(std::sqrt(2.8 / accuracy) - 1e-9));
}

RingSurface Sphere(const Vec3& center, double radius, int rings) {
  RingSurface s;
  s.center = center;
  s.r = [radius](double t) { return radius * std::sin(t); };
  s.z = [radius](double t) { return radius * std::cos(t); };
  s.rings = rings;
  s.name = "sphere";
  return s;
}

RingSurface Spheroid(const Vec3& center, double a, double b, int rings) {
  RingSurface s = Sphere(center, 1.0, rings);
  s.r = [b](double t) { return b * std::sin(t); };
  s.z = [a](double t) { return a * std::cos(t); };
  s.name = "spheroid";
  return s;
}

}  // namespace efish::bem3d
