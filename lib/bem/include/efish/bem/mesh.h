// Boundary meshes of straight (constant) elements. Every closed boundary is traversed with the
// water on its left (tank counter-clockwise, bodies clockwise) so that the element normal
// n = (t_y, -t_x) points out of the water (docs/conventions.md).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "efish/bem_base/boundary.h"
#include "efish/core/polyline.h"
#include "efish/core/types.h"

namespace efish::bem {

using bem_base::Bc;
using bem_base::BoundaryKind;
using bem_base::ElementBc;

struct Element {
  Vec2 a, b;         ///< end points [m], water on the left of a -> b
  int boundary = 0;  ///< index into Mesh::boundaries
  ElementBc bc;

  Vec2 Midpoint() const { return 0.5 * (a + b); }
  double Length() const { return (b - a).norm(); }
  /// Unit normal pointing out of the water.
  Vec2 Normal() const {
    const Vec2 t = (b - a) / Length();
    return {t.y(), -t.x()};
  }
};

struct Boundary {
  std::string name;
  BoundaryKind kind = BoundaryKind::kMixed;
  double conductivity_ratio = 1.0;  ///< gamma_inside / gamma_water (kTransmission)
  bool outer = false;               ///< the tank (water inside it)
  int first = 0, count = 0;         ///< element range
};

struct Mesh {
  std::vector<Element> elements;
  std::vector<Boundary> boundaries;

  int size() const { return static_cast<int>(elements.size()); }
  /// True when the mesh has an outer (tank) boundary; otherwise the water is unbounded.
  bool Bounded() const;
  /// Largest distance between element end points (bounding-box diagonal) [m].
  double Diameter() const;
  /// Number of distinct electrode ids (max id + 1).
  int ElectrodeCount() const;
  /// Vertices of boundary i (the start point of each of its elements).
  std::vector<Vec2> BoundaryVertices(int i) const;
};

/// Maps a segment tag to the boundary condition of the elements cut from that segment.
using TagBc = std::function<ElementBc(int tag)>;

/// How polygon segments are cut into elements.
enum class Grading {
  kNone,       ///< uniform elements of about element_size
  kGeometric,  ///< from min_size at a singular vertex, growing by `ratio` up to element_size
  kAlgebraic,  ///< x = L (u)^beta toward a singular vertex (u uniform): sizes ~ h^beta there,
               ///< ratios -> 1 as h -> 0, which keeps constant elements O(h^2) at corners
};

/// Element sizes for cutting polygon segments. Singular vertices: where the tag changes (an
/// electrode edge: the flux has an r^-1/2 singularity there) and corners: the polygon's own
/// corner flags when it has them, else vertices turning by more than corner_angle_deg.
struct Meshing {
  double element_size = 0.01;  ///< target (largest) length [m]
  Grading grading = Grading::kNone;
  double min_size = 0.0;  ///< kGeometric: element at the singular vertex [m]
  double ratio = 1.5;     ///< kGeometric: growth factor
  double beta = 2.0;      ///< kAlgebraic: grading exponent (>= 1)
  /// kAlgebraic: length of the graded zone at each singular end [m]; the rest of a longer
  /// segment is uniform. 0 = grade the whole segment (what convergence studies need: a graded
  /// zone that shrinks with h would only give O(h) at corners).
  double graded_zone = 0.0;
  double corner_angle_deg = 1.0;
  /// Optional: the size of a segment's elements by its tag, outside its graded zones (unset, or
  /// a size <= 0: element_size). The graded zones are cut at element_size as before, so a
  /// coarser tag keeps the fine grading at its singular ends and is coarse only between them.
  std::function<double(int tag)> size_of_tag = nullptr;
};

/// Appends a closed polygon as a boundary. `water_inside` = this is the tank. The polygon may be
/// given in either orientation: it is reoriented so the water is on the left. Segments are cut
/// into elements of about `meshing.element_size`, graded toward singular vertices (Meshing).
int AddPolygon(Mesh& mesh, const TaggedPolygon& polygon, bool water_inside, const TagBc& bc,
               const Meshing& meshing, const std::string& name,
               BoundaryKind kind = BoundaryKind::kMixed, double conductivity_ratio = 1.0);

/// Appends a circle discretised by n chords (vertices on the circle), all with one condition.
/// `bc_of_point` gives the condition at each element midpoint projected on the circle.
int AddCircle(Mesh& mesh, const Vec2& center, double radius, int n, bool water_inside,
              const std::function<ElementBc(const Vec2& on_circle)>& bc_of_point,
              const std::string& name, BoundaryKind kind = BoundaryKind::kMixed,
              double conductivity_ratio = 1.0);

/// Appends all of `other` (boundaries renumbered) to `mesh`.
void Append(Mesh& mesh, const Mesh& other);

/// Checks the geometry: each boundary closed and simple, oriented with the water on its left,
/// boundaries not crossing, every body inside the tank and outside every other body.
/// Throws InputError naming the boundary and the problem.
void ValidateMesh(const Mesh& mesh);

}  // namespace efish::bem
