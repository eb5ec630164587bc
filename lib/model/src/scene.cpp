#include "efish/model/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "efish/core/polyline.h"

namespace efish::model {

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

Shape::Nearest Shape::NearestBoundary(const Vec2& p) const {
  if (kind == Kind::kCircle) {
    const Vec2 d = p - center;
    const double r = d.norm();
    const Vec2 n = r > 0 ? Vec2(d / r) : Vec2(1.0, 0.0);
    return {center + radius * n, n};
  }
  const std::size_t n = vertices.size();
  double best = std::numeric_limits<double>::infinity(), area2 = 0.0;
  Vec2 point = vertices.front(), edge = Vec2::UnitX();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = vertices[i];
    const Vec2& b = vertices[(i + 1) % n];
    area2 += a.x() * b.y() - b.x() * a.y();
    const Vec2 ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const Vec2 c = a + t * ab;
    const double d2 = (p - c).squaredNorm();
    if (d2 < best) best = d2, point = c, edge = ab;
  }
  const Vec2 d = p - point;
  const double dist = std::sqrt(best);
  const double scale = std::max(edge.norm(), 1e-300);
  if (dist > 1e-12 * scale) return {point, Vec2(d / dist * (Contains(p) ? -1.0 : 1.0))};
  // On the boundary: the edge's normal, to the right of a counter-clockwise edge.
  const Vec2 right = Vec2(edge.y(), -edge.x()).normalized();
  return {point, area2 > 0 ? right : Vec2(-right)};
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

}  // namespace efish::model
