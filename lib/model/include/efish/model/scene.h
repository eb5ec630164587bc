// The scene: the water, the tank and the fixed bodies in it as exact shapes (polygons and
// circles), independent of any mesh. The electric layer meshes it (docs/bem.md), the swimming
// part checks contacts against it (docs/simulator.md), calibration builds one per measured
// configuration (docs/calibration.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "efish/core/types.h"

namespace efish::model {

/// The water of the Electro-AmphiBot's tank: gamma [S/m] (docs/physics.md section 1).
inline constexpr double kWaterConductivity_S_m = 0.04;

/// A closed 2-D shape: a circle or a simple polygon (either orientation).
struct Shape {
  enum class Kind { kCircle, kPolygon };
  Kind kind = Kind::kPolygon;
  Vec2 center = Vec2::Zero();  ///< circle centre [m]
  double radius = 0.0;         ///< circle radius [m]
  std::vector<Vec2> vertices;  ///< polygon vertices [m]

  static Shape Circle(const Vec2& center, double radius);
  static Shape Polygon(std::vector<Vec2> vertices);
  /// The rectangle of extent `size` centred at `center`, rotated by `angle_rad` counter-clockwise.
  static Shape Rectangle(const Vec2& center, const Vec2& size, double angle_rad = 0.0);

  /// True for points strictly inside (points on the boundary may go either way).
  bool Contains(const Vec2& p) const;
  /// Distance from p to the boundary [m].
  double DistanceToBoundary(const Vec2& p) const;
  /// True when the closed polygon `outline` crosses the boundary.
  bool Crosses(const std::vector<Vec2>& outline) const;
  /// A point of the boundary (to test whether an outline encloses the shape).
  Vec2 BoundaryPoint() const;

  /// The boundary point nearest to p and the unit normal there that leaves the shape.
  struct Nearest {
    Vec2 point;
    Vec2 outward;
  };
  /// For p off the boundary the normal is along p - point (signed by Contains); on it, the
  /// nearest edge's (polygon) or the radial one (circle).
  Nearest NearestBoundary(const Vec2& p) const;
};

/// What a fixed body is made of (docs/bem.md, boundary kinds).
enum class Material {
  kInsulating,        ///< no current through its surface
  kPerfectConductor,  ///< one unknown (floating) potential, zero net current
  kFiniteConductor,   ///< conductivity `conductivity_S_m`: current flows through it
};

/// A body read from a Gmsh surface file (the 3-D model only, docs/bem3d.md).
struct MeshBody {
  std::string file;             ///< MSH 4.1 ASCII
  std::string group;            ///< its one physical surface group
  double scale = 1.0;           ///< the file's length unit [m] (0.001: millimetres)
  Vec3 offset = Vec3::Zero();   ///< added after scaling [m]
  double z_min = 0, z_max = 0;  ///< its vertical extent once placed [m]
};

/// A fixed body: a vertical prism of `shape` through the whole water column, a sphere
/// (`sphere_z_m` set: centre (shape.center, z), radius shape.radius; the 3-D model only) or a
/// Gmsh body (`mesh` set: `shape` is the convex hull of its plan view; the 3-D model only).
struct SceneObject {
  std::string name;
  Shape shape;
  Material material = Material::kInsulating;
  double conductivity_S_m = 0.0;  ///< kFiniteConductor only
  std::optional<double> sphere_z_m;
  std::optional<MeshBody> mesh;

  /// The body's widest horizontal section within heights [z0, z1] (a robot's vertical extent);
  /// none when a sphere does not reach that band.
  std::optional<Shape> SectionBetween(double z0, double z1) const;
};

/// A free-standing electrode at an imposed potential: a vertical cylinder through the water
/// column, or a sphere (`z_m` set: the 3-D model only).
struct SceneElectrode {
  std::string name;
  Vec2 center = Vec2::Zero();
  double radius_m = 0.0;
  double potential_V = 0.0;
  std::optional<double> z_m;

  /// As SceneObject::SectionBetween.
  std::optional<Shape> SectionBetween(double z0, double z1) const;
};

/// A body's horizontal section with the name messages give it ("object 'A'").
struct NamedShape {
  Shape shape;
  std::string name;
};

struct Scene {
  double conductivity_S_m = kWaterConductivity_S_m;  ///< the water's gamma [S/m]
  /// The insulating tank (water inside); none: unbounded water.
  std::optional<Shape> tank;
  std::vector<SceneObject> objects;
  std::vector<SceneElectrode> electrodes;

  /// The widest horizontal sections within heights [z0, z1] of the bodies that reach that band
  /// (objects, then free-standing electrodes): what a robot of that height can touch.
  std::vector<NamedShape> SectionsBetween(double z0, double z1) const;
};

}  // namespace efish::model
