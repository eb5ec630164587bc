#include "efish/model/scene.h"

#include <cmath>

#include "efish/core/polyline.h"

namespace efish {

Shape Shape::Circle(const Vec2& center, double radius) {
  Shape s;
  s.kind = Kind::kCircle;
  s.center = center;
  s.radius = radius;
  return s;
}

Shape Shape::Polygon(std::vector<Vec2> vertices) {
  Shape s;
  s.kind = Kind::kPolygon;
  s.vertices = std::move(vertices);
  return s;
}

Shape Shape::Rectangle(const Vec2& center, const Vec2& size, double angle_rad) {
  const Pose2 pose{center, angle_rad};
  const Vec2 h = 0.5 * size;
  return Polygon({pose.Apply({-h.x(), -h.y()}), pose.Apply({h.x(), -h.y()}),
                  pose.Apply({h.x(), h.y()}), pose.Apply({-h.x(), h.y()})});
}

bool Shape::Contains(const Vec2& p) const {
  if (kind == Kind::kCircle) return (p - center).norm() < radius;
  return PointInPolygon(p, vertices);
}

double Shape::DistanceToBoundary(const Vec2& p) const {
  if (kind == Kind::kCircle) return std::abs((p - center).norm() - radius);
  return DistanceToPolygon(p, vertices);
}

bool Shape::Crosses(const std::vector<Vec2>& outline) const {
  if (kind == Kind::kPolygon) return PolygonsCross(outline, vertices);
  // A circle crosses the outline when some edge has points both inside and outside it: the
  // edge's nearest point is inside while one of its ends is outside.
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const Vec2& a = outline[i];
    const Vec2& b = outline[(i + 1) % outline.size()];
    const bool a_out = (a - center).norm() >= radius, b_out = (b - center).norm() >= radius;
    if (a_out != b_out) return true;
    if (a_out && b_out && DistanceToSegment(center, a, b) < radius) return true;
  }
  return false;
}

Vec2 Shape::BoundaryPoint() const {
  return kind == Kind::kCircle ? Vec2(center + Vec2(radius, 0.0)) : vertices.front();
}

}  // namespace efish
