#include "efish/model/scene.h"

#include <algorithm>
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

namespace {
// The widest section of a sphere (centre height zc, radius r) within [z0, z1].
std::optional<Shape> SphereSection(const Vec2& c, double zc, double r, double z0, double z1) {
  const double dz = zc - std::clamp(zc, z0, z1);
  if (std::abs(dz) >= r) return std::nullopt;
  return Shape::Circle(c, std::sqrt(r * r - dz * dz));
}
}  // namespace

std::optional<Shape> SceneObject::SectionBetween(double z0, double z1) const {
  if (mesh) {
    if (mesh->z_max <= z0 || mesh->z_min >= z1) return std::nullopt;
    return shape;  // the plan view's hull: conservative
  }
  if (!sphere_z_m) return shape;
  return SphereSection(shape.center, *sphere_z_m, shape.radius, z0, z1);
}

std::optional<Shape> SceneElectrode::SectionBetween(double z0, double z1) const {
  if (!z_m) return Shape::Circle(center, radius_m);
  return SphereSection(center, *z_m, radius_m, z0, z1);
}

std::vector<NamedShape> Scene::SectionsBetween(double z0, double z1) const {
  std::vector<NamedShape> out;
  for (const SceneObject& o : objects) {
    if (auto section = o.SectionBetween(z0, z1))
      out.push_back({*section, "object '" + o.name + "'"});
  }
  for (const SceneElectrode& e : electrodes) {
    if (auto section = e.SectionBetween(z0, z1))
      out.push_back({*section, "electrode '" + e.name + "'"});
  }
  return out;
}

}  // namespace efish
