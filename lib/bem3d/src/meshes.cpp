#include "efish/bem3d/meshes.h"

#include <algorithm>
#include <cmath>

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
