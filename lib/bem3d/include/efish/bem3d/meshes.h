// Parametric surface meshes with deterministic refinement (docs/bem3d.md): surfaces of
// revolution about z cut into latitude rings, so that any prescribed polar angle (an electrode's
// rim) is a ring of mesh vertices and its edge lies on mesh edges.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "efish/bem3d/mesh.h"

namespace efish::bem3d {

/// The boundary condition of a triangle, from the unit direction of its centroid seen from the
/// surface's centre and its polar angle about z.
using BcOfDirection = std::function<ElementBc(const Vec3& direction, double polar_angle)>;

struct RingSurface {
  Vec3 center = Vec3::Zero();
  /// The meridian: radius from the axis r(t) and height z(t) for t in [0, pi] (t = 0 and pi are
  /// the poles, where r = 0).
  std::function<double(double)> r, z;
  int rings = 8;  ///< latitude intervals from pole to pole (about pi / h_t)
  /// Parameter values that must be rings (electrode rims), strictly inside (0, pi).
  std::vector<double> rims;
  bool water_inside = false;  ///< a tank (normals outward) or a body (normals inward)
  BcOfDirection bc;
  std::string name = "surface";
  BoundaryKind kind = BoundaryKind::kMixed;
  double conductivity_ratio = 1.0;
};

/// Appends the ring surface as one boundary. Each ring k has max(3, round(2 pi r(t_k) / h))
/// vertices, h the mean meridian step, so the triangles stay close to equilateral; neighbouring
/// rings are joined by a zipper of triangles.
int AddRingSurface(Mesh& mesh, const RingSurface& surface);

/// A sphere of radius a: r = a sin t, z = a cos t (t the polar angle).
RingSurface Sphere(const Vec3& center, double radius, int rings);

/// The rings a sphere needs for its currents to be within `accuracy` (relative) of the converged
/// ones: the currents of the sphere suite converge as C / rings^2 with C from 1.4 to 2.8 (the
/// floating conducting sphere's 2.7e-3 at 32 rings the largest; docs/bem3d.md "Verification"),
/// so ceil(sqrt(2.8 / accuracy)) (17 at 1 %). A hemispherical electrode (half a sphere) gets half
/// as many, rounded up, from rim to pole.
int RingsForAccuracy(double accuracy);
/// A prolate spheroid with semi-axis a along z and b < a across: r = b sin t, z = a cos t.
RingSurface Spheroid(const Vec3& center, double a, double b, int rings);

/// The planar gap between a loop and a circle inside it, triangulated in rings on common rays
/// (the hole a column cuts in the tank's floor, the skin around a hemispherical electrode): the
/// rays are about 2 pi r / h evenly spaced azimuths (at least `min_rays`) plus one through each
/// loop vertex; `layers` rings from the circle (layer 0, the rim) toward the loop, each a fraction
/// of the way along every ray; the outermost ring is fanned to the loop's edges.
struct AnnulusMesh {
  std::vector<double> azimuths;  ///< the rays, ascending in [0, 2 pi)
  int layers = 1;
  std::vector<Vec2> points;  ///< ray k of layer l at index l * azimuths.size() + k
  /// Clockwise in the plane; an index i >= 0 is points[i], i < 0 the loop's vertex -1 - i.
  std::vector<std::array<int, 3>> triangles;
};
/// `loop` in the plane, counter-clockwise and star-shaped about `center`, around the circle of
/// `radius`. Throws InputError "`what` cannot be cut / joined ..." when it cannot be meshed so.
AnnulusMesh MeshAnnulus(const std::vector<Vec2>& loop, const Vec2& center, double radius,
                        double element_m, int min_rays, const std::string& what);

/// A rectangular box (a tank: water inside, the default) cut into a tensor grid of triangles.
/// Element sizes along each axis grow from `focus_element_m` at `focus` (the robot, the
/// objects) as focus_element_m (1 + growth d), d the distance, up to `element_m`; refinement
/// scales both sizes, so the whole surface refines.
struct BoxSurface {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Ones();
  double element_m = 0.1;
  Vec3 focus = Vec3::Zero();
  double focus_element_m = 0.0;  ///< 0: uniform elements of element_m
  double growth = 10.0;          ///< [1/m]
  bool water_inside = true;
  /// The condition of a triangle from its centroid and its outward normal (out of the box).
  std::function<ElementBc(const Vec3& centroid, const Vec3& normal)> bc;
  std::string name = "tank";

  /// A vertical cylinder from the floor (z = lo) to the lid (z = hi) (water inside the box
  /// only): the floor and the lid get a hole each, the cylinder's side is its own open boundary
  /// (`on_tank`). The grid cells that come within element_m / 2 of the cylinder are taken out
  /// and the gap between their staircase and the cylinder's rim is filled with rings.
  struct Column {
    Vec2 center = Vec2::Zero();
    double radius = 0.05;
    double element_m = 0.01;  ///< around and up the side, and across the gap
    std::string name = "column";
    BoundaryKind kind = BoundaryKind::kMixed;  ///< kMixed (with `bc`) or kFloating
    ElementBc bc;                              ///< kMixed: the side's condition
  };
  std::vector<Column> columns;
};

/// Appends the box as one boundary (its index is returned), then its columns' sides, one
/// boundary each. Throws InputError when a column comes within a grid cell of a wall or of
/// another column.
int AddBox(Mesh& mesh, const BoxSurface& box);

/// The grid points from lo to hi, graded toward focus as AddBox does (exposed for tests).
std::vector<double> GradedAxis(double lo, double hi, double focus, double h, double h_focus,
                               double growth);

}  // namespace efish::bem3d
