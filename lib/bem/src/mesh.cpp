#include "efish/bem/mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "efish/core/error.h"

namespace efish::bem {

bool Mesh::Bounded() const {
  return std::any_of(boundaries.begin(), boundaries.end(),
                     [](const Boundary& b) { return b.outer; });
}

double Mesh::Diameter() const {
  if (elements.empty()) return 1.0;
  Vec2 lo = elements[0].a, hi = elements[0].a;
  for (const auto& e : elements) {
    lo = lo.cwiseMin(e.a).cwiseMin(e.b);
    hi = hi.cwiseMax(e.a).cwiseMax(e.b);
  }
  return (hi - lo).norm();
}

int Mesh::ElectrodeCount() const {
  int n = 0;
  for (const auto& e : elements) n = std::max(n, e.bc.electrode + 1);
  return n;
}

std::vector<Vec2> Mesh::BoundaryVertices(int i) const {
  std::vector<Vec2> v;
  const Boundary& b = boundaries[i];
  for (int k = 0; k < b.count; ++k) v.push_back(elements[b.first + k].a);
  return v;
}

namespace {

// Cuts [0, len] into pieces of about h (uniform_size when positive, else m.element_size), graded
// toward each end flagged singular; graded zones, and a graded segment too short for a uniform
// middle, are cut at m.element_size. Returns the interior break points as fractions of len,
// ascending.
std::vector<double> CutSegment(double len, bool grade_start, bool grade_end, const Meshing& m,
                               double uniform_size = 0.0) {
  const double h = uniform_size > 0.0 ? uniform_size : m.element_size;
  std::vector<double> breaks;
  const bool graded = grade_start || grade_end;
  if (m.grading == Grading::kAlgebraic && graded && m.graded_zone > 0.0) {
    // Graded zones of length `zone` at the singular ends, uniform in between.
    const int ends = (grade_start ? 1 : 0) + (grade_end ? 1 : 0);
    if (len > (ends + 1) * m.graded_zone) {
      Meshing whole = m;
      whole.graded_zone = 0.0;
      const double z = m.graded_zone;
      std::vector<double> cuts;  // absolute positions
      double pos = 0.0;
      if (grade_start) {
        for (double f : CutSegment(z, true, false, whole)) cuts.push_back(f * z);
        cuts.push_back(z);
        pos = z;
      }
      const double mid_end = grade_end ? len - z : len;
      const int n_mid = std::max(1, static_cast<int>(std::ceil((mid_end - pos) / h - 1e-9)));
      for (int k = 1; k < n_mid; ++k) cuts.push_back(pos + (mid_end - pos) * k / n_mid);
      if (grade_end) {
        cuts.push_back(mid_end);
        for (double f : CutSegment(z, false, true, whole)) cuts.push_back(mid_end + f * z);
      }
      for (double& c : cuts) c /= len;
      return cuts;
    }
  }
  if (m.grading == Grading::kAlgebraic && graded) {
    // u uniform on [0, 1]; x = g(u), g = u^beta from a graded end (mirrored for the other end;
    // both ends: each half maps from its end). The largest element is ~ beta * len / n.
    const double beta = std::max(1.0, m.beta);
    const int n = std::max(2, static_cast<int>(std::ceil(beta * len / m.element_size - 1e-9)));
    auto g = [&](double u) {
      if (grade_start && grade_end) {
        return u < 0.5 ? 0.5 * std::pow(2 * u, beta) : 1.0 - 0.5 * std::pow(2 * (1 - u), beta);
      }
      return grade_start ? std::pow(u, beta) : 1.0 - std::pow(1.0 - u, beta);
    };
    for (int k = 1; k < n; ++k) breaks.push_back(g(static_cast<double>(k) / n));
    return breaks;
  }
  std::vector<double> sizes_start, sizes_end;
  auto geometric = [&](std::vector<double>& s, double budget) {
    if (m.grading != Grading::kGeometric || m.min_size <= 0.0 || m.ratio <= 1.0) return;
    double size = m.min_size, used = 0.0;
    while (size < h && used + size < budget) {
      s.push_back(size);
      used += size;
      size *= m.ratio;
    }
  };
  if (grade_start) geometric(sizes_start, grade_end ? 0.5 * len : len);
  if (grade_end) geometric(sizes_end, grade_start ? 0.5 * len : len);
  double used = 0.0;
  for (double s : sizes_start) used += s;
  for (double s : sizes_end) used += s;
  const double rest = len - used;
  const int n_mid =
      std::max(rest > 1e-12 * len ? 1 : 0, static_cast<int>(std::ceil(rest / h - 1e-9)));
  std::vector<double> sizes = sizes_start;
  for (int i = 0; i < n_mid; ++i) sizes.push_back(rest / n_mid);
  sizes.insert(sizes.end(), sizes_end.rbegin(), sizes_end.rend());
  double total = 0.0;
  for (double s : sizes) total += s;
  double acc = 0.0;
  for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
    acc += sizes[i];
    breaks.push_back(acc / total);
  }
  return breaks;
}

}  // namespace

int AddPolygon(Mesh& mesh, const TaggedPolygon& polygon_in, bool water_inside, const TagBc& bc,
               const Meshing& meshing, const std::string& name, BoundaryKind kind,
               double conductivity_ratio) {
  if (polygon_in.size() < 3 || polygon_in.tags.size() != polygon_in.size()) {
    throw InputError(name + ": a boundary polygon needs >= 3 vertices and one tag per segment");
  }
  if (!(meshing.element_size > 0.0)) throw InputError(name + ": element size must be positive");
  const double area = SignedArea(polygon_in.vertices);
  if (area == 0.0) throw InputError(name + ": the polygon has zero area");
  // Water on the left: the tank counter-clockwise (area > 0), bodies clockwise (area < 0).
  const bool flip = water_inside ? area < 0 : area > 0;
  const TaggedPolygon polygon = flip ? Reversed(polygon_in) : polygon_in;
  const int n = static_cast<int>(polygon.size());

  Boundary boundary{name, kind, conductivity_ratio, water_inside, mesh.size(), 0};
  const int index = static_cast<int>(mesh.boundaries.size());
  for (int i = 0; i < n; ++i) {
    const int prev_tag = polygon.tags[(i + n - 1) % n], next_tag = polygon.tags[(i + 1) % n];
    const int tag = polygon.tags[i];
    const Vec2 a = polygon.Start(i), b = polygon.End(i);
    const double len = (b - a).norm();
    // Turning angles at the two ends of this segment.
    const double cos_corner = std::cos(DegToRad(meshing.corner_angle_deg));
    const Vec2 t = (b - a) / len;
    const Vec2 t_prev = (a - polygon.Start((i + n - 1) % n)).normalized();
    const Vec2 t_next = (polygon.End((i + 1) % n) - b).normalized();
    const bool flagged = !polygon.corners.empty();
    const bool corner_start = flagged ? polygon.corners[i] : t_prev.dot(t) < cos_corner;
    const bool corner_end = flagged ? polygon.corners[(i + 1) % n] : t.dot(t_next) < cos_corner;
    const bool grade_start = prev_tag != tag || corner_start;
    const bool grade_end = next_tag != tag || corner_end;
    const auto breaks = CutSegment(len, grade_start, grade_end, meshing,
                                   meshing.size_of_tag ? meshing.size_of_tag(tag) : 0.0);
    const ElementBc ebc = bc(tag);
    Vec2 start = a;
    for (std::size_t k = 0; k <= breaks.size(); ++k) {
      const Vec2 end = k < breaks.size() ? Vec2(a + breaks[k] * (b - a)) : b;
      mesh.elements.push_back({start, end, index, ebc});
      start = end;
    }
  }
  boundary.count = mesh.size() - boundary.first;
  mesh.boundaries.push_back(boundary);
  return index;
}

int AddCircle(Mesh& mesh, const Vec2& center, double radius, int n, bool water_inside,
              const std::function<ElementBc(const Vec2&)>& bc_of_point, const std::string& name,
              BoundaryKind kind, double conductivity_ratio) {
  if (n < 3 || !(radius > 0.0)) throw InputError(name + ": a circle needs radius > 0 and n >= 3");
  const int index = static_cast<int>(mesh.boundaries.size());
  Boundary boundary{name, kind, conductivity_ratio, water_inside, mesh.size(), n};
  const double sign = water_inside ? 1.0 : -1.0;  // counter-clockwise around water
  auto point = [&](double angle) {
    return Vec2(center + radius * Vec2(std::cos(angle), std::sin(angle)));
  };
  for (int i = 0; i < n; ++i) {
    const double t0 = sign * 2.0 * kPi * i / n, t1 = sign * 2.0 * kPi * (i + 1) / n;
    const Vec2 mid_on_circle = point(0.5 * (t0 + t1));
    mesh.elements.push_back(
        {point(t0), i + 1 == n ? point(0.0) : point(t1), index, bc_of_point(mid_on_circle)});
  }
  mesh.boundaries.push_back(boundary);
  return index;
}

void Append(Mesh& mesh, const Mesh& other) {
  const int boundary_offset = static_cast<int>(mesh.boundaries.size());
  const int element_offset = mesh.size();
  for (Boundary b : other.boundaries) {
    b.first += element_offset;
    mesh.boundaries.push_back(b);
  }
  for (Element e : other.elements) {
    e.boundary += boundary_offset;
    mesh.elements.push_back(e);
  }
}

void ValidateMesh(const Mesh& mesh) {
  int outer_count = 0;
  for (std::size_t i = 0; i < mesh.boundaries.size(); ++i) {
    const Boundary& b = mesh.boundaries[i];
    if (b.outer) ++outer_count;
    if (b.count < 3) throw InputError(b.name + ": a boundary needs at least 3 elements");
    for (int k = 0; k < b.count; ++k) {
      const Element& e = mesh.elements[b.first + k];
      const Element& next = mesh.elements[b.first + (k + 1) % b.count];
      if (!(e.Length() > 0.0) || !e.a.allFinite() || !e.b.allFinite()) {
        throw InputError(b.name + ": element " + std::to_string(k) +
                         " is degenerate or not finite");
      }
      if ((e.b - next.a).norm() > 1e-12 * (1.0 + e.b.norm())) {
        throw InputError(b.name + ": the contour is open (element " + std::to_string(k) +
                         " does not end where the next one starts)");
      }
      if (b.kind == BoundaryKind::kTransmission && !(b.conductivity_ratio > 0.0)) {
        throw InputError(b.name + ": a conductive body needs a positive conductivity");
      }
    }
    const auto v = mesh.BoundaryVertices(static_cast<int>(i));
    if (auto why = FindSelfIntersection(v)) {
      throw InputError(b.name + ": the contour intersects itself: " + *why);
    }
    const double area = SignedArea(v);
    if (b.outer ? area <= 0 : area >= 0) {
      throw InputError(b.name + ": wrong orientation (the water must be on the left)");
    }
  }
  if (outer_count > 1) throw InputError("the scene has more than one tank");
  for (std::size_t i = 0; i < mesh.boundaries.size(); ++i) {
    const auto vi = mesh.BoundaryVertices(static_cast<int>(i));
    for (std::size_t j = i + 1; j < mesh.boundaries.size(); ++j) {
      const auto vj = mesh.BoundaryVertices(static_cast<int>(j));
      const Boundary &bi = mesh.boundaries[i], &bj = mesh.boundaries[j];
      if (PolygonsCross(vi, vj)) {
        throw InputError(bi.name + " and " + bj.name + " overlap (their contours cross)");
      }
      if (bi.outer || bj.outer) {
        const auto& body = bi.outer ? bj : bi;
        const auto& tank = bi.outer ? vi : vj;
        const auto& vb = bi.outer ? vj : vi;
        if (!PointInPolygon(vb[0], tank)) throw InputError(body.name + " lies outside the tank");
      } else if (PointInPolygon(vi[0], vj) || PointInPolygon(vj[0], vi)) {
        throw InputError(bi.name + " and " + bj.name + " overlap (one lies inside the other)");
      }
    }
  }
}

}  // namespace efish::bem
