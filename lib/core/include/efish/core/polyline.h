// Closed polylines whose segments carry integer tags (electrode id, wall, object id...).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "efish/core/types.h"

namespace efish {

/// A closed polygon: vertex i joins vertex i+1 (and the last joins the first) by segment i,
/// which carries tags[i].
struct TaggedPolygon {
  std::vector<Vec2> vertices;  ///< [m]
  std::vector<int> tags;       ///< one per segment (same size as vertices)
  /// Optional: which vertices are genuine corners (for mesh grading). Empty = unknown (a mesher
  /// then decides from the turning angle).
  std::vector<bool> corners;

  std::size_t size() const { return vertices.size(); }
  const Vec2& Start(std::size_t i) const { return vertices[i]; }
  const Vec2& End(std::size_t i) const { return vertices[(i + 1) % vertices.size()]; }
};

/// Signed area: positive when the polygon runs counter-clockwise.
double SignedArea(const std::vector<Vec2>& vertices);

/// Perimeter of the closed polygon.
double Perimeter(const std::vector<Vec2>& vertices);

/// Reverses the direction of travel, keeping each segment's tag on the same segment.
TaggedPolygon Reversed(const TaggedPolygon& polygon);

/// True when segments [a0,a1] and [b0,b1] intersect (touching counts).
bool SegmentsIntersect(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1);

/// Describes the first self-intersection of a closed polygon (non-adjacent segments that meet,
/// or a zero-length segment), or nothing when the polygon is simple. O(n^2).
std::optional<std::string> FindSelfIntersection(const std::vector<Vec2>& vertices);

/// True when two closed polygons have intersecting edges (O(n m)).
bool PolygonsCross(const std::vector<Vec2>& a, const std::vector<Vec2>& b);

/// Point-in-polygon test (even-odd rule); points on the boundary may go either way.
bool PointInPolygon(const Vec2& p, const std::vector<Vec2>& vertices);

/// Shortest distance from p to the polygon's boundary.
double DistanceToPolygon(const Vec2& p, const std::vector<Vec2>& vertices);

/// Shortest distance from p to the segment [a, b].
double DistanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b);

}  // namespace efish
