#include "efish/electric/mesh_body.h"

#include <algorithm>

#include "efish/bem3d/gmsh.h"
#include "efish/core/error.h"

namespace efish::electric {

bem3d::Mesh ReadMeshBody(const model::MeshBody& body, model::Material material,
                         double conductivity_ratio, const std::string& name) {
  bem3d::GroupSpec spec;
  spec.bc = bem3d::ElementBc{bem3d::Bc::kNeumann, 0.0, -1};
  if (material == model::Material::kPerfectConductor) spec.kind = bem3d::BoundaryKind::kFloating;
  if (material == model::Material::kFiniteConductor) {
    spec.kind = bem3d::BoundaryKind::kTransmission;
    spec.conductivity_ratio = conductivity_ratio;
  }
  bem3d::Mesh mesh = bem3d::ReadGmsh(body.file, {{body.group, spec}});
  // Only the vertices its triangles use (a file may hold other nodes), scaled and placed.
  std::vector<int> index(mesh.vertices.size(), -1);
  std::vector<Vec3> used;
  for (bem3d::Triangle& t : mesh.triangles) {
    for (int& v : t.v) {
      if (index[v] < 0) {
        index[v] = static_cast<int>(used.size());
        used.push_back(body.scale * mesh.vertices[v] + body.offset);
      }
      v = index[v];
    }
  }
  mesh.vertices = std::move(used);
  for (bem3d::Boundary& b : mesh.boundaries) b.name = name;
  return mesh;
}

model::Shape PlanHull(const bem3d::Mesh& mesh) {
  std::vector<Vec2> p;
  for (const Vec3& v : mesh.vertices) p.push_back(v.head<2>());
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) throw InputError("a mesh body needs at least 3 vertices");
  auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  // Andrew's monotone chain.
  std::vector<Vec2> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return model::Shape::Polygon(hull);
}

}  // namespace efish::electric
