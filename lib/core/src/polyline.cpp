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

namespace {
// Calls f(i, j) for every pair of segment i of contour `a` and segment j of contour `b` (a
// closed polygon each; `b` may be `a`, then i < j) whose bounding boxes share a cell of a uniform
// grid over both: a superset of the pairs that touch, found in about O(n) for segments of
// similar lengths instead of the O(n^2) of every pair (a contour of 1e5 segments: seconds, not
// hours). f returns false to stop.
template <class F>
void ForNearbySegments(const std::vector<Vec2>& a, const std::vector<Vec2>& b, bool same, F&& f) {
  const std::size_t na = a.size(), nb = b.size();
  if (na == 0 || nb == 0) return;
  Vec2 lo = a[0], hi = a[0];
  double total = 0.0;
  for (const auto* v : {&a, &b}) {
    for (std::size_t i = 0; i < v->size(); ++i) {
      lo = lo.cwiseMin((*v)[i]);
      hi = hi.cwiseMax((*v)[i]);
      total += ((*v)[(i + 1) % v->size()] - (*v)[i]).norm();
    }
  }
  const double mean = total / static_cast<double>(na + nb);
  const Vec2 span = (hi - lo).cwiseMax(Vec2::Constant(1e-300));
  // Cells of about two mean segments, at most ~4 (na + nb) of them.
  const double limit = 2.0 * std::sqrt(static_cast<double>(na + nb));
  const int cx = std::clamp(static_cast<int>(span.x() / (2 * mean + 1e-300)), 1,
                            static_cast<int>(std::max(1.0, limit)));
  const int cy = std::clamp(static_cast<int>(span.y() / (2 * mean + 1e-300)), 1,
                            static_cast<int>(std::max(1.0, limit)));
  auto cell_x = [&](double x) {
    return std::clamp(static_cast<int>((x - lo.x()) / span.x() * cx), 0, cx - 1);
  };
  auto cell_y = [&](double y) {
    return std::clamp(static_cast<int>((y - lo.y()) / span.y() * cy), 0, cy - 1);
  };
  struct Box {
    int x0, x1, y0, y1;
  };
  auto box = [&](const std::vector<Vec2>& v, std::size_t i) {
    const Vec2 &p = v[i], &q = v[(i + 1) % v.size()];
    return Box{cell_x(std::min(p.x(), q.x())), cell_x(std::max(p.x(), q.x())),
               cell_y(std::min(p.y(), q.y())), cell_y(std::max(p.y(), q.y()))};
  };
  // b's segments by cell (a CSR list), then a's segments against the cells they cover; a pair
  // is reported from the lowest cell both cover, so once.
  std::vector<int> count(static_cast<std::size_t>(cx) * cy + 1, 0);
  std::vector<Box> boxes_b(nb);
  for (std::size_t j = 0; j < nb; ++j) {
    boxes_b[j] = box(b, j);
    for (int x = boxes_b[j].x0; x <= boxes_b[j].x1; ++x)
      for (int y = boxes_b[j].y0; y <= boxes_b[j].y1; ++y) ++count[x * cy + y + 1];
  }
  for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
  std::vector<int> fill(count.begin(), count.end() - 1), members(count.back());
  for (std::size_t j = 0; j < nb; ++j) {
    for (int x = boxes_b[j].x0; x <= boxes_b[j].x1; ++x)
      for (int y = boxes_b[j].y0; y <= boxes_b[j].y1; ++y)
        members[fill[x * cy + y]++] = static_cast<int>(j);
  }
  for (std::size_t i = 0; i < na; ++i) {
    const Box bi = same ? boxes_b[i] : box(a, i);
    for (int x = bi.x0; x <= bi.x1; ++x) {
      for (int y = bi.y0; y <= bi.y1; ++y) {
        const int c = x * cy + y;
        for (int k = count[c]; k < count[c + 1]; ++k) {
          const std::size_t j = static_cast<std::size_t>(members[k]);
          if (same && j <= i) continue;
          const Box& bj = boxes_b[j];
          if (std::max(bi.x0, bj.x0) != x || std::max(bi.y0, bj.y0) != y) continue;  // not first
          if (!f(i, j)) return;
        }
      }
    }
  }
}
}  // namespace

std::optional<std::string> FindSelfIntersection(const std::vector<Vec2>& v) {
  const std::size_t n = v.size();
  if (n < 3)
    return std::string("a closed contour needs at least 3 vertices, got ") + std::to_string(n);
  for (std::size_t i = 0; i < n; ++i) {
    if ((v[(i + 1) % n] - v[i]).norm() == 0.0) {
      return "segment " + std::to_string(i) + " has zero length";
    }
  }
  // The first crossing pair (i, then j, smallest) of non-adjacent segments, as a loop over every
  // pair would report it.
  std::optional<std::pair<std::size_t, std::size_t>> first;
  ForNearbySegments(v, v, true, [&](std::size_t i, std::size_t j) {
    if (j == i + 1 || (i == 0 && j == n - 1)) return true;  // adjacent segments share a vertex
    if (first && std::pair(i, j) >= *first) return true;
    if (SegmentsIntersect(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n])) first = std::pair(i, j);
    return true;
  });
  if (!first) return std::nullopt;
  const std::size_t i = first->first, j = first->second;
  std::ostringstream os;
  os << "segments " << i << " and " << j << " intersect (near (" << v[i].x() << ", " << v[i].y()
     << "))";
  return os.str();
}

bool PolygonsCross(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  bool cross = false;
  ForNearbySegments(a, b, false, [&](std::size_t i, std::size_t j) {
    cross = SegmentsIntersect(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()]);
    return !cross;
  });
  return cross;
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
