#include "efish/bem3d/meshes.h"

#include <algorithm>
#include <cmath>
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
  for (int a = 0; a < 3; ++a) {  // the face's normal axis
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const int fixed = side ? static_cast<int>(axis[a].size()) - 1 : 0;
      for (std::size_t i = 0; i + 1 < axis[u].size(); ++i) {
        for (std::size_t j = 0; j + 1 < axis[v].size(); ++j) {
          std::array<int, 3> c[4];
          const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
          for (int k = 0; k < 4; ++k) {
            c[k][a] = fixed;
            c[k][u] = static_cast<int>(i) + di[k];
            c[k][v] = static_cast<int>(j) + dj[k];
          }
          const int q[4] = {vertex(c[0]), vertex(c[1]), vertex(c[2]), vertex(c[3])};
          for (const auto& tri :
               {std::array<int, 3>{q[0], q[1], q[2]}, std::array<int, 3>{q[0], q[2], q[3]}}) {
            Triangle t{tri, index, {}};
            const Vec3 p0 = mesh.vertices[tri[0]], p1 = mesh.vertices[tri[1]],
                       p2 = mesh.vertices[tri[2]];
            const Vec3 cen = (p0 + p1 + p2) / 3.0;
            Vec3 outward = Vec3::Zero();
            outward[a] = side ? 1.0 : -1.0;
            const bool faces_out = (p1 - p0).cross(p2 - p0).dot(outward) > 0;
            if (faces_out != box.water_inside) std::swap(t.v[1], t.v[2]);
            t.bc = box.bc ? box.bc(cen, outward) : ElementBc{};
            mesh.triangles.push_back(t);
          }
        }
      }
    }
  }
  b.count = mesh.size() - b.first;
  mesh.boundaries.push_back(b);
  return index;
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
