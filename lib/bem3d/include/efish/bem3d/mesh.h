// Surface meshes of flat triangles for the 3-D Laplace BEM (docs/bem3d.md). Every closed surface
// is oriented so that its triangles' normals n = (v1 - v0) x (v2 - v0) / |...| point out of the
// water (into the walls and the bodies), as the 2-D boundaries do. Boundary kinds and element
// conditions are the 2-D ones (efish/bem_base/boundary.h).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include "efish/bem_base/boundary.h"

#include "efish/core/types.h"

namespace efish::bem3d {

using bem_base::Bc;
using bem_base::BoundaryKind;
using bem_base::ElementBc;

struct Triangle {
  std::array<int, 3> v{};  ///< vertex indices
  int boundary = 0;        ///< index into Mesh::boundaries
  ElementBc bc;
};

struct Boundary {
  std::string name;
  BoundaryKind kind = BoundaryKind::kMixed;
  double conductivity_ratio = 1.0;  ///< gamma_inside / gamma_water (kTransmission)
  bool outer = false;               ///< the tank (water inside it)
  int first = 0, count = 0;         ///< triangle range
  /// An open surface that closes the water together with the tank (the side of a column from
  /// the floor to the free surface, where the tank has holes): checked for closure with it.
  bool on_tank = false;
};

/// Geometry of one triangle, precomputed.
struct Facet {
  std::array<Vec3, 3> p;
  Vec3 centroid, normal;  ///< unit normal, out of the water
  double area = 0.0;
};

struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;
  std::vector<Boundary> boundaries;

  int size() const { return static_cast<int>(triangles.size()); }
  bool Bounded() const;
  /// Number of distinct electrode ids (max id + 1).
  int ElectrodeCount() const;
  Facet FacetOf(int t) const;
  /// Bounding-box diagonal [m].
  double Diameter() const;
};

/// Appends `other` (vertices, triangles and boundaries renumbered) to `mesh`.
void Append(Mesh& mesh, const Mesh& other);

/// Checks what the solver relies on: indices in range, no degenerate triangle, every boundary a
/// closed two-manifold (each edge shared by exactly two of its triangles, used once in each
/// direction: a consistent orientation), facing out of the water; boundaries `on_tank` count
/// as part of the tank's surface. Throws InputError naming the boundary and the edge.
void ValidateMesh(const Mesh& mesh);

}  // namespace efish::bem3d
