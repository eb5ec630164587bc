#include "efish/core/polyline.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace efish {

double SignedArea(const std::vector<Vec2>& v) {
  double a = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) a += Cross2(v[i], v[(i + 1) % v.size()]);
  return 0.5 * a;
}

double Perimeter(const std::vector<Vec2>& v) {
  double l = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) l += (v[(i + 1) % v.size()] - v[i]).norm();
  return l;
}

TaggedPolygon Reversed(const TaggedPolygon& p) {
  // Segment i joins v[i] -> v[i+1]; reversed, it joins v[i+1] -> v[i].
  TaggedPolygon r;
  const std::size_t n = p.size();
  r.vertices.resize(n);
  r.tags.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    r.vertices[k] = p.vertices[(n - k) % n];
    r.tags[k] = p.tags[(2 * n - k - 1) % n];
  }
  if (!p.corners.empty()) {
    r.corners.resize(n);
    for (std::size_t k = 0; k < n; ++k) r.corners[k] = p.corners[(n - k) % n];
  }
  return r;
}

namespace {
// Sign of the turn a -> b -> c; 0 when the three points are collinear to within round-off
// (relative 1e-9 of the lengths involved, so nearly collinear chains are not mistaken for
// crossings).
int Orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double v = Cross2(b - a, c - a);
  const double scale = (b - a).norm() * (c - a).norm();
  if (std::abs(v) <= 1e-9 * scale) return 0;
  return v > 0 ? 1 : -1;
}
bool OnSegment(const Vec2& a, const Vec2& b, const Vec2& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}
}  // namespace

bool SegmentsIntersect(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) {
  const int o1 = Orientation(a0, a1, b0), o2 = Orientation(a0, a1, b1);
  const int o3 = Orientation(b0, b1, a0), o4 = Orientation(b0, b1, a1);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && OnSegment(a0, a1, b0)) return true;
  if (o2 == 0 && OnSegment(a0, a1, b1)) return true;
  if (o3 == 0 && OnSegment(b0, b1, a0)) return true;
  if (o4 == 0 && OnSegment(b0, b1, a1)) return true;
  return false;
}

std::optional<std::string> FindSelfIntersection(const std::vector<Vec2>& v) {
  const std::size_t n = v.size();
  if (n < 3)
    return std::string("a closed contour needs at least 3 vertices, got ") + std::to_string(n);
  for (std::size_t i = 0; i < n; ++i) {
    if ((v[(i + 1) % n] - v[i]).norm() == 0.0) {
      return "segment " + std::to_string(i) + " has zero length";
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing segment
      if (SegmentsIntersect(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n])) {
        std::ostringstream os;
        os << "segments " << i << " and " << j << " intersect (near (" << v[i].x() << ", "
           << v[i].y() << "))";
        return os.str();
      }
    }
  }
  return std::nullopt;
}

bool PolygonsCross(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) {
      if (SegmentsIntersect(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) return true;
    }
  }
  return false;
}

bool PointInPolygon(const Vec2& p, const std::vector<Vec2>& v) {
  bool inside = false;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    if ((v[i].y() > p.y()) != (v[j].y() > p.y())) {
      const double x =
          v[j].x() + (p.y() - v[j].y()) * (v[i].x() - v[j].x()) / (v[i].y() - v[j].y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

double DistanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

double DistanceToPolygon(const Vec2& p, const std::vector<Vec2>& v) {
  double best = INFINITY;
  for (std::size_t i = 0; i < v.size(); ++i) {
    best = std::min(best, DistanceToSegment(p, v[i], v[(i + 1) % v.size()]));
  }
  return best;
}

}  // namespace efish
