#include "efish/bem3d/mesh.h"

#include <algorithm>
#include <map>
#include <sstream>

#include "efish/core/error.h"

namespace efish::bem3d {

bool Mesh::Bounded() const {
  return std::any_of(boundaries.begin(), boundaries.end(),
                     [](const Boundary& b) { return b.outer; });
}

int Mesh::ElectrodeCount() const {
  int n = 0;
  for (const Triangle& t : triangles) n = std::max(n, t.bc.electrode + 1);
  return n;
}

Facet Mesh::FacetOf(int t) const {
  Facet f;
  for (int k = 0; k < 3; ++k) f.p[k] = vertices[triangles[t].v[k]];
  const Vec3 c = (f.p[1] - f.p[0]).cross(f.p[2] - f.p[0]);
  f.area = 0.5 * c.norm();
  f.normal = c / c.norm();
  f.centroid = (f.p[0] + f.p[1] + f.p[2]) / 3.0;
  return f;
}

double Mesh::Diameter() const {
  if (vertices.empty()) return 0.0;
  Vec3 lo = vertices[0], hi = vertices[0];
  for (const Vec3& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return (hi - lo).norm();
}

void Append(Mesh& mesh, const Mesh& other) {
  const int v0 = static_cast<int>(mesh.vertices.size());
  const int t0 = mesh.size();
  const int b0 = static_cast<int>(mesh.boundaries.size());
  mesh.vertices.insert(mesh.vertices.end(), other.vertices.begin(), other.vertices.end());
  for (Boundary b : other.boundaries) {
    b.first += t0;
    mesh.boundaries.push_back(b);
  }
  for (Triangle t : other.triangles) {
    for (int& i : t.v) i += v0;
    t.boundary += b0;
    mesh.triangles.push_back(t);
  }
}

void ValidateMesh(const Mesh& mesh) {
  const int nv = static_cast<int>(mesh.vertices.size());
  int outer = -1;
  for (std::size_t bi = 0; bi < mesh.boundaries.size(); ++bi) {
    const Boundary& b = mesh.boundaries[bi];
    if (b.outer && b.on_tank) throw InputError(b.name + ": a tank cannot lie on a tank");
    if (b.outer) {
      if (outer >= 0)
        throw InputError(b.name + ": a second tank (only one boundary may hold the water)");
      outer = static_cast<int>(bi);
    }
  }
  // The closed surfaces: each boundary alone, but the tank with the open surfaces on it.
  std::vector<std::vector<int>> surfaces;
  for (std::size_t bi = 0; bi < mesh.boundaries.size(); ++bi) {
    const Boundary& b = mesh.boundaries[bi];
    if (b.on_tank) {
      if (outer < 0) throw InputError(b.name + ": lies on a tank, but there is no tank");
      continue;
    }
    surfaces.push_back({static_cast<int>(bi)});
    if (b.outer) {
      for (std::size_t bj = 0; bj < mesh.boundaries.size(); ++bj)
        if (mesh.boundaries[bj].on_tank) surfaces.back().push_back(static_cast<int>(bj));
    }
  }
  for (const std::vector<int>& surface : surfaces) {
    const Boundary& first = mesh.boundaries[surface[0]];
    std::string name = first.name;
    for (std::size_t k = 1; k < surface.size(); ++k)
      name += (k == 1 ? " with " : ", ") + mesh.boundaries[surface[k]].name;
    // Directed edge -> number of uses.
    std::map<std::pair<int, int>, int> edges;
    double volume = 0.0;  // signed: > 0 when the normals point out of the enclosed volume
    int triangles = 0;
    for (const int bi : surface) {
      const Boundary& b = mesh.boundaries[bi];
      for (int t = b.first; t < b.first + b.count; ++t) {
        const Triangle& tri = mesh.triangles[t];
        if (tri.boundary != bi)
          throw InputError(b.name + ": triangle " + std::to_string(t) +
                           " is in another boundary's range");
        for (int k = 0; k < 3; ++k) {
          if (tri.v[k] < 0 || tri.v[k] >= nv)
            throw InputError(b.name + ": triangle " + std::to_string(t) +
                             " has a vertex index out of range");
        }
        if (!(mesh.FacetOf(t).area > 0.0))
          throw InputError(b.name + ": triangle " + std::to_string(t) +
                           " is degenerate (zero area)");
        for (int k = 0; k < 3; ++k) ++edges[{tri.v[k], tri.v[(k + 1) % 3]}];
        const auto& p = mesh.vertices;
        volume += p[tri.v[0]].dot(p[tri.v[1]].cross(p[tri.v[2]])) / 6.0;
        ++triangles;
      }
    }
    if (triangles < 4) throw InputError(name + ": a closed surface needs at least 4 triangles");
    for (const auto& [e, uses] : edges) {
      const auto back = edges.find({e.second, e.first});
      std::string problem;
      if (uses > 1) {
        problem = "is used twice in the same direction (inconsistent orientation or non-manifold)";
      } else if (back == edges.end()) {
        problem = "belongs to one triangle only (the surface is open)";
      }
      if (!problem.empty()) {
        std::ostringstream os;
        os << name << ": the edge between vertices " << e.first << " and " << e.second << " "
           << problem;
        throw InputError(os.str());
      }
    }
    // Normals out of the water: out of the tank's volume, into a body's.
    if (first.outer ? !(volume > 0) : !(volume < 0)) {
      throw InputError(name +
                       ": the triangles face the wrong way (their normals must point out of " +
                       "the water: " + (first.outer ? "out of the tank" : "into the body") + ")");
    }
  }
}

}  // namespace efish::bem3d
