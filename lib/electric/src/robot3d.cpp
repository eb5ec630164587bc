#include "efish/electric/robot3d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "efish/bem3d/meshes.h"
#include "efish/core/error.h"

namespace efish::electric {

namespace {

double Cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// The smallest angle of the triangle abc [rad].
double MinAngle(const Vec2& a, const Vec2& b, const Vec2& c) {
  auto angle = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    const Vec2 u = q - p, v = r - p;
    return std::atan2(std::abs(Cross(u, v)), u.dot(v));
  };
  return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)});
}

// Ear clipping of a simple counter-clockwise polygon without collinear vertices, taking at each
// step the ear whose smallest angle is largest (fewer slivers).
std::vector<std::array<int, 3>> EarClip(const std::vector<Vec2>& p, std::vector<int> left) {
  std::vector<std::array<int, 3>> out;
  while (left.size() > 3) {
    const int n = static_cast<int>(left.size());
    int best = -1;
    double best_angle = -1.0;
    for (int k = 0; k < n; ++k) {
      const int a = left[(k + n - 1) % n], b = left[k], c = left[(k + 1) % n];
      if (Cross(p[b] - p[a], p[c] - p[b]) <= 0) continue;  // reflex: not an ear
      bool empty = true;
      for (int j = 0; j < n && empty; ++j) {
        const int v = left[j];
        if (v == a || v == b || v == c) continue;
        empty = !(Cross(p[b] - p[a], p[v] - p[a]) >= 0 && Cross(p[c] - p[b], p[v] - p[b]) >= 0 &&
                  Cross(p[a] - p[c], p[v] - p[c]) >= 0);
      }
      if (!empty) continue;
      const double q = MinAngle(p[a], p[b], p[c]);
      if (q > best_angle) {
        best_angle = q;
        best = k;
      }
    }
    if (best < 0) throw InternalError("robot cap: no ear found (the outline is not simple)");
    out.push_back({left[(best + n - 1) % n], left[best], left[(best + 1) % n]});
    left.erase(left.begin() + best);
  }
  out.push_back({left[0], left[1], left[2]});
  return out;
}

// Triangulates a simple counter-clockwise polygon whose straight runs carry many collinear
// vertices (the outline cut into element-sized pieces). Ear clipping may leave a degenerate
// triangle (a, b, c) with b on the segment ac; it is removed by splitting the triangle across ac,
// (c, a, d), at b into (a, b, d) and (b, c, d), which keeps the triangulation conforming.
std::vector<std::array<int, 3>> Triangulate(const std::vector<Vec2>& p) {
  std::vector<int> all(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) all[i] = static_cast<int>(i);
  std::vector<std::array<int, 3>> t = EarClip(p, all);
  auto degenerate = [&](const std::array<int, 3>& x) {
    const Vec2 u = p[x[1]] - p[x[0]], v = p[x[2]] - p[x[0]];
    return std::abs(Cross(u, v)) <= 1e-12 * u.norm() * v.norm();
  };
  for (int guard = 0; guard < 100000; ++guard) {
    std::size_t bad = 0;
    while (bad < t.size() && !degenerate(t[bad])) ++bad;
    if (bad == t.size()) return t;
    // The vertex between the other two.
    std::array<int, 3> d = t[bad];
    int mid = 0;
    for (int k = 0; k < 3; ++k) {
      const Vec2 a = p[d[(k + 1) % 3]], c = p[d[(k + 2) % 3]], b = p[d[k]];
      if ((b - a).dot(c - b) >= 0) mid = k;
    }
    const int b = d[mid], a = d[(mid + 1) % 3], c = d[(mid + 2) % 3];
    t.erase(t.begin() + static_cast<long>(bad));
    bool split = false;
    for (std::size_t i = 0; i < t.size() && !split; ++i) {
      for (int k = 0; k < 3; ++k) {
        const int x = t[i][k], y = t[i][(k + 1) % 3], z = t[i][(k + 2) % 3];
        if ((x == a && y == c) || (x == c && y == a)) {
          t[i] = {x, b, z};
          t.push_back({b, y, z});
          split = true;
          break;
        }
      }
    }
    if (!split) throw InternalError("robot cap: a degenerate triangle on the outline");
  }
  throw InternalError("robot cap: triangulation did not finish");
}

// Refines a planar triangulation of the polygon p[0..boundary) until no inner edge is longer
// than h: the longest inner edge over h is bisected in both triangles that share it (so the mesh
// stays conforming; the polygon's own edges are never split, as the sides share them). New
// vertices are appended to p.
void RefineToSize(std::vector<Vec2>& p, std::vector<std::array<int, 3>>& tris, double h) {
  const int boundary = static_cast<int>(p.size());
  auto key = [](int a, int b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
  auto on_boundary = [boundary](int a, int b) {
    return a < boundary && b < boundary &&
           (std::abs(a - b) == 1 || std::abs(a - b) == boundary - 1);
  };
  for (int guard = 0; guard < 1000000; ++guard) {
    // The longest edge of all (deterministic: the first of the longest).
    double longest = h * (1 + 1e-9);
    std::pair<int, int> edge{-1, -1};
    for (const auto& t : tris) {
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        const double len = (p[a] - p[b]).norm();
        if (len > longest && !on_boundary(a, b)) {
          longest = len;
          edge = key(a, b);
        }
      }
    }
    if (edge.first < 0) return;
    const int m = static_cast<int>(p.size());
    p.push_back(0.5 * (p[edge.first] + p[edge.second]));
    std::vector<std::array<int, 3>> next;
    for (const auto& t : tris) {
      int k = 0;
      for (; k < 3; ++k)
        if (key(t[k], t[(k + 1) % 3]) == edge) break;
      if (k == 3) {
        next.push_back(t);
        continue;
      }
      const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
      next.push_back({a, m, c});
      next.push_back({m, b, c});
    }
    tris.swap(next);
  }
  throw InternalError("robot cap: refinement did not finish");
}

}  // namespace

namespace {

// Arc length along a closed polygon: the vertices' positions and the point at any position.
struct Arclength {
  const std::vector<Vec2>* v = nullptr;
  std::vector<double> at;  // at[i]: vertex i; at[n]: the perimeter
  explicit Arclength(const std::vector<Vec2>& vertices) : v(&vertices), at{0.0} {
    const std::size_t n = vertices.size();
    for (std::size_t i = 0; i < n; ++i)
      at.push_back(at.back() + (vertices[(i + 1) % n] - vertices[i]).norm());
  }
  double length() const { return at.back(); }
  double Wrap(double s) const {
    const double L = length();
    s = std::fmod(s, L);
    return s < 0 ? s + L : s;
  }
  // The signed offset of s from c, in (-L/2, L/2].
  double Offset(double s, double c) const {
    double d = Wrap(s - c);
    return d > 0.5 * length() ? d - length() : d;
  }
  Vec2 Point(double s) const {
    s = Wrap(s);
    const std::size_t n = v->size();
    std::size_t i = std::upper_bound(at.begin(), at.end(), s) - at.begin();
    i = std::min(std::max<std::size_t>(i, 1), n) - 1;
    const double len = at[i + 1] - at[i];
    const double t = len > 0 ? (s - at[i]) / len : 0.0;
    return (*v)[i] + ((*v)[(i + 1) % n] - (*v)[i]) * t;
  }
};

// A hemispherical electrode's square of skin: the outline from lo to hi (arc lengths, lo may
// exceed hi across the outline's start) by [-half, half] in height, about its centre c.
struct Block {
  int electrode = 0;
  double c = 0, lo = 0, hi = 0, radius = 0, half = 0;
  double u_lo = 0, u_hi = 0;   // lo and hi as offsets from c along the outline
  Vec2 normal = Vec2::Zero();  // out of the body at the centre
  // Whether the outline from offset u0 to u1 (from c) lies in the square, to round-off.
  bool Spans(double u0, double u1) const { return u0 >= u_lo - 1e-12 && u1 <= u_hi + 1e-12; }
};

// Where electrode e (0..4) sits on the outline: the middle of its run of tagged segments, with
// the outward normal there (from the chord over half its radius on either side).
struct OnSkin {
  double s = 0;
  Vec2 point = Vec2::Zero(), normal = Vec2::Zero();
};
OnSkin ElectrodeOnSkin(const TaggedPolygon& outline, const Arclength& arc, int e, double radius) {
  const std::string name = "electrode e" + std::to_string(e + 1);
  double first = -1, last = -1;  // the run of segments tagged e + 1
  const std::size_t n = outline.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (outline.tags[i] != e + 1) continue;
    if (outline.tags[(i + n - 1) % n] != e + 1) {
      if (first >= 0) throw InternalError(name + ": its skin piece is not one run");
      first = arc.at[i];
    }
    if (outline.tags[(i + 1) % n] != e + 1) last = arc.at[i + 1];
  }
  if (first < 0) throw InternalError(name + ": not on the outline");
  OnSkin out;
  out.s = arc.Wrap(first + 0.5 * arc.Offset(last, first));
  out.point = arc.Point(out.s);
  const Vec2 d = arc.Point(out.s + 0.25 * radius) - arc.Point(out.s - 0.25 * radius);
  out.normal = Vec2(d.y(), -d.x()).normalized();  // the outline runs counter-clockwise
  return out;
}

// Whether the point p of the outline lies on the caudal fin: behind the step along link 3 and
// within the fin's half thickness of link 3's axis. (The second condition matters when the body
// folds: at joints of 70-85 degrees the head lies behind the step along link 3's axis too, and
// was taken for the fin, its edges left square.)
bool OnFin(const model::RobotGeometry& g, const Pose2& nose, const std::array<double, 2>& q,
           const Vec2& p) {
  auto heading = [](double t) { return Vec2(std::cos(t), std::sin(t)); };
  const Vec2 h0 = heading(nose.theta), h1 = heading(nose.theta + q[0]),
             h2 = heading(nose.theta + q[0] + q[1]);
  const Vec2 joint2 = nose.position - g.joint1_m * h0 - (g.joint2_m - g.joint1_m) * h1;
  const double eps = 1e-9 * g.length_m;
  return g.joint2_m + (joint2 - p).dot(h2) > g.fin_start_m + eps &&
         std::abs(Cross(h2, p - joint2)) <= 0.5 * g.fin_thickness_m + eps;
}

// Where vertex P of a counter-clockwise polygon goes when the segment before it moves inward by
// d1 and the one after it by d2 (n1, n2: their inward unit normals): the meeting point of the two
// moved lines, or, for (nearly) parallel segments, P moved by the mean along their mean normal.
Vec2 Inset(const Vec2& P, const Vec2& n1, double d1, const Vec2& n2, double d2) {
  if (d1 == 0 && d2 == 0) return P;
  const double det = Cross(n1, n2);
  if (std::abs(det) < 1e-9) return P + 0.5 * (d1 + d2) * (n1 + n2).normalized();
  return P + Vec2(d1 * n2.y() - d2 * n1.y(), n1.x() * d2 - n2.x() * d1) / det;
}

}  // namespace

std::array<std::vector<Vec2>, 5> HemisphereSections(const model::RobotGeometry& g,
                                                    const Pose2& nose,
                                                    const std::array<double, 2>& joints) {
  const TaggedPolygon outline = model::RobotOutline(g, nose, joints);
  const Arclength arc(outline.vertices);
  std::array<std::vector<Vec2>, 5> out;
  for (int e = 0; e < 5; ++e) {
    const double a = 0.5 * g.electrodes[e].size_m;
    const OnSkin at = ElectrodeOnSkin(outline, arc, e, a);
    const Vec2 t(-at.normal.y(), at.normal.x());
    for (int k = 0; k <= 16; ++k) {
      const double phi = kPi * (k / 16.0 - 0.5);
      out[e].push_back(at.point + a * (std::cos(phi) * at.normal + std::sin(phi) * t));
    }
  }
  return out;
}

bem3d::Mesh BuildRobotMesh3(const model::RobotGeometry& g, const Pose2& nose,
                            const std::array<double, 2>& joints, double zc, const Meshing3& m) {
  const double h = m.robot_element_m;
  if (!(h > 0)) throw InputError("3-D robot mesh: the element size must be positive");
  const bool hemispheres = m.electrodes == ElectrodeShape3::kHemisphere;
  if (hemispheres && !(m.electrode_element_m > 0))
    throw InputError("3-D robot mesh: the electrodes' element size must be positive");
  // The domes' element size: at most the electrodes' size, and fine enough for the accuracy's
  // rings from rim to pole on the smallest dome.
  double he = m.electrode_element_m;
  if (hemispheres && m.accuracy > 0) {
    const int rings = (bem3d::RingsForAccuracy(m.accuracy) + 1) / 2;
    for (const auto& e : g.electrodes) he = std::min(he, 0.5 * kPi * 0.5 * e.size_m / rings);
  }
  model::RobotGeometry geometry = g;
  geometry.arc_segment_m = std::min(g.arc_segment_m, h);
  const TaggedPolygon outline = model::RobotOutline(geometry, nose, joints);
  const Arclength arc(outline.vertices);
  // Hemispheres: each on a square of skin of side 3 radii about its outline piece's centre.
  std::vector<Block> blocks;
  for (int e = 0; hemispheres && e < 5; ++e) {
    const std::string name = "electrode e" + std::to_string(e + 1);
    const std::size_t n = outline.size();
    const OnSkin at = ElectrodeOnSkin(outline, arc, e, 0.5 * g.electrodes[e].size_m);
    Block b;
    b.electrode = e;
    b.radius = 0.5 * g.electrodes[e].size_m;
    b.half = 1.5 * b.radius;
    b.c = at.s;
    b.normal = at.normal;
    if (!(b.half < 0.5 * g.height_m))
      throw InputError(name + ": a hemisphere of diameter " + std::to_string(2 * b.radius) +
                       " m needs a body taller than " + std::to_string(3 * b.radius) + " m");
    if (!OnFin(g, nose, joints, at.point) && b.half > 0.5 * g.height_m - g.edge_radius_m + 1e-12)
      throw InputError(name + ": a hemisphere of diameter " + std::to_string(2 * b.radius) +
                       " m needs " + std::to_string(b.half) +
                       " m of flat side above and below the axis, and robot.body.edge_radius_m "
                       "= " +
                       std::to_string(g.edge_radius_m) + " m leaves " +
                       std::to_string(0.5 * g.height_m - g.edge_radius_m) + " m");
    // The ends, snapped to an outline vertex within h / 4 (no slivers beside them), but never
    // nearer the centre than 1.25 a (the square must stay clear of the rim).
    auto snap = [&](double s) {
      s = arc.Wrap(s);
      for (std::size_t i = 0; i <= n; ++i) {
        if (std::abs(arc.Offset(arc.at[i], s)) < 0.25 * h &&
            std::abs(arc.Offset(arc.at[i], b.c)) >= 1.25 * b.radius)
          return arc.Wrap(arc.at[i]);
      }
      return s;
    };
    b.lo = snap(b.c - b.half);
    b.hi = snap(b.c + b.half);
    b.u_lo = arc.Offset(b.lo, b.c);
    b.u_hi = arc.Offset(b.hi, b.c);
    for (std::size_t i = 0; i < n; ++i) {
      const double u = arc.Offset(arc.at[i], b.c);
      if (!outline.corners.empty() && outline.corners[i] && u > b.u_lo + 1e-12 &&
          u < b.u_hi - 1e-12)
        throw InputError(name + ": a hemisphere of diameter " + std::to_string(2 * b.radius) +
                         " m does not fit on a smooth stretch of skin (it needs " +
                         std::to_string(3 * b.radius) + " m without a corner)");
    }
    for (const Block& o : blocks) {
      const double gap = std::abs(arc.Offset(o.c, b.c));
      if (gap < o.half + b.half)
        throw InputError(name + ": its hemisphere's square of skin overlaps electrode e" +
                         std::to_string(o.electrode + 1) + "'s");
    }
    blocks.push_back(b);
  }
  // The outline cut into pieces of at most h (and at the blocks' ends), each with its segment's
  // tag and its start's arc length.
  std::vector<Vec2> P;
  std::vector<int> tag;
  std::vector<std::size_t> seg;  // the outline segment a piece starts on
  std::vector<double> frac;      // and where on it, from 0 (its start) to 1
  std::vector<double> S;
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const Vec2 a = outline.Start(i), b = outline.End(i);
    const double s0 = arc.at[i], s1 = arc.at[i + 1];
    std::vector<double> cuts = {s0};
    for (const Block& bl : blocks) {
      for (double s : {bl.lo, bl.hi}) {
        if (s > s0 + 1e-12 && s < s1 - 1e-12) cuts.push_back(s);
      }
    }
    std::sort(cuts.begin(), cuts.end());
    cuts.push_back(s1);
    for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
      const double len = cuts[c + 1] - cuts[c];
      // Inside a hemisphere's square the skin takes the electrodes' element size.
      double size = h;
      for (const Block& bl : blocks) {
        const double mid = arc.Offset(0.5 * (cuts[c] + cuts[c + 1]), bl.c);
        if (mid > bl.u_lo && mid < bl.u_hi) size = std::min(h, he);
      }
      const int n = std::max(1, static_cast<int>(std::ceil(len / size - 1e-9)));
      for (int k = 0; k < n; ++k) {
        if (cuts.size() == 2) {  // the segment uncut (the patch mesh's formula)
          frac.push_back(double(k) / n);
          P.push_back(a + (b - a) * frac.back());
        } else {
          frac.push_back((cuts[c] - s0 + len * k / n) / (s1 - s0));
          P.push_back(a + (b - a) * frac.back());
        }
        S.push_back(cuts[c] + len * k / n);
        seg.push_back(i);
        tag.push_back(outline.tags[i]);
      }
    }
  }
  // Heights: the body's bottom to top, with every electrode's edges (or its square's) as levels,
  // and the rounded edges' quarter circles (radius rr, from H/2 - rr to H/2) cut into
  // ceil((pi/2) rr / h) equal angles. Each level j has the inset of the modules' outline there
  // and the tilt of the skin's normal out of the horizontal (positive toward the top).
  const double H2 = 0.5 * g.height_m, rr = g.edge_radius_m;
  if (!(rr >= 0 && 2 * rr < g.width_m && 2 * rr < g.height_m))
    throw InputError("robot.body.edge_radius_m: " + std::to_string(rr) +
                     " m must be in [0, min(width, height) / 2)");
  std::set<double> breaks = {-H2, H2};
  if (rr > 0) {
    breaks.insert(-(H2 - rr));
    breaks.insert(H2 - rr);
  }
  for (std::size_t i = 0; i < g.electrodes.size(); ++i) {
    const auto& e = g.electrodes[i];
    if (!(e.size_m < g.height_m))
      throw InputError("3-D robot mesh: an electrode must be smaller than the body's height");
    if (!hemispheres) {
      breaks.insert(-0.5 * e.size_m);
      breaks.insert(0.5 * e.size_m);
      const bool on_fin = e.arclength_m > g.fin_start_m;
      if (!on_fin && 0.5 * e.size_m > H2 - rr + 1e-12)
        throw InputError("electrode e" + std::to_string(i + 1) + ": a patch of " +
                         std::to_string(e.size_m) +
                         " m needs that much flat side about the axis, and "
                         "robot.body.edge_radius_m = " +
                         std::to_string(rr) + " m leaves " + std::to_string(2 * (H2 - rr)) + " m");
    }
  }
  for (const Block& b : blocks) {
    breaks.insert(-b.half);
    breaks.insert(b.half);
  }
  std::vector<double> z, inset, tilt;
  for (auto it = breaks.begin(); std::next(it) != breaks.end(); ++it) {
    const double lo = *it, hi = *std::next(it);
    if (rr > 0 && (hi <= -(H2 - rr) + 1e-12 || lo >= H2 - rr - 1e-12)) {
      // On a quarter circle: the angle from the flat side (top) or from the cap (bottom).
      const bool top = lo >= H2 - rr - 1e-12;
      auto angle_at = [&](double zz) {
        const double c = top ? (zz - (H2 - rr)) / rr : 1 - (zz + H2) / rr;
        return top ? std::asin(std::clamp(c, 0.0, 1.0)) : std::acos(std::clamp(c, 0.0, 1.0));
      };
      const double a0 = angle_at(lo), a1 = angle_at(hi);
      const int n = std::max(1, static_cast<int>(std::ceil((a1 - a0) * rr / h - 1e-9)));
      for (int k = 0; k < n; ++k) {
        const double a = a0 + (a1 - a0) * k / n;
        z.push_back(k == 0 ? lo : top ? H2 - rr + rr * std::sin(a) : -H2 + rr * (1 - std::cos(a)));
        // The inset of the modules' outline: rr (1 - cos) of the angle from the flat side.
        inset.push_back(top ? rr * (1 - std::cos(a)) : rr * (1 - std::sin(a)));
        tilt.push_back(top ? a : -(0.5 * kPi - a));
      }
      continue;
    }
    double size = h;
    for (const Block& b : blocks) {
      if (lo >= -b.half - 1e-12 && hi <= b.half + 1e-12) size = std::min(h, he);
    }
    const int n = std::max(1, static_cast<int>(std::ceil((hi - lo) / size - 1e-9)));
    for (int k = 0; k < n; ++k) {
      z.push_back(lo + (hi - lo) * k / n);
      inset.push_back(0.0);
      tilt.push_back(0.0);
    }
  }
  z.push_back(H2);
  inset.push_back(rr);
  tilt.push_back(0.5 * kPi);
  const int np = static_cast<int>(P.size()), nz = static_cast<int>(z.size());
  // The outline's segments: their inward normals and which are rounded (not the fin's). A level
  // moves the rounded segments in by its inset (their corners to where the moved lines meet) and
  // keeps each piece point at its place along its segment, so that short pieces next to a corner
  // do not turn over.
  const std::size_t ns = outline.size();
  std::vector<Vec2> normal(ns);
  std::vector<bool> rounded(ns);
  for (std::size_t i = 0; i < ns; ++i) {
    const Vec2 d = outline.End(i) - outline.Start(i);
    normal[i] = Vec2(-d.y(), d.x()).normalized();  // the polygon runs counter-clockwise
    rounded[i] = rr > 0 && !OnFin(g, nose, joints, 0.5 * (outline.Start(i) + outline.End(i)));
  }
  auto level = [&](int j) {
    std::vector<Vec2> corner(ns);
    for (std::size_t i = 0; i < ns; ++i) {
      const std::size_t before = (i + ns - 1) % ns;
      corner[i] = Inset(outline.vertices[i], normal[before], rounded[before] ? inset[j] : 0.0,
                        normal[i], rounded[i] ? inset[j] : 0.0);
    }
    std::vector<Vec2> out(np);
    for (int k = 0; k < np; ++k) {
      const std::size_t i = seg[k];
      out[k] = inset[j] == 0 ? P[k] : corner[i] + (corner[(i + 1) % ns] - corner[i]) * frac[k];
    }
    return out;
  };
  const std::vector<Vec2> top_outline = level(nz - 1);
  if (rr > 0) {
    if (const auto crossing = FindSelfIntersection(top_outline);
        crossing || SignedArea(top_outline) <= 0)
      throw InputError("robot.body.edge_radius_m: " + std::to_string(rr) +
                       " m is too large for the body at this pose: the outline moved in by it is "
                       "not simple (" +
                       (crossing ? *crossing : std::string("it turned over")) + ")");
  }
  bem3d::Mesh mesh;
  for (int j = 0; j < nz; ++j) {
    const std::vector<Vec2> Pj = j == nz - 1 ? top_outline : level(j);
    for (int k = 0; k < np; ++k) mesh.vertices.push_back(Vec3(Pj[k].x(), Pj[k].y(), zc + z[j]));
  }
  auto id = [np](int k, int j) { return j * np + (k % np); };
  mesh.boundaries.push_back({"robot", bem3d::BoundaryKind::kMixed, 1.0, false, 0, 0});
  // Normals out of the water: into the body.
  auto add = [&](int a, int b, int c, const Vec3& inward, const bem3d::ElementBc& bc) {
    bem3d::Triangle t{{a, b, c}, 0, bc};
    const Vec3 n = (mesh.vertices[b] - mesh.vertices[a]).cross(mesh.vertices[c] - mesh.vertices[a]);
    if (n.dot(inward) < 0) std::swap(t.v[1], t.v[2]);
    mesh.triangles.push_back(t);
  };
  // The block a side cell (piece k, level j) belongs to, or -1.
  auto block_of = [&](int k, int j) {
    for (std::size_t q = 0; q < blocks.size(); ++q) {
      const Block& b = blocks[q];
      const double u0 = arc.Offset(S[k], b.c);
      const double u1 = u0 + arc.Offset(S[(k + 1) % np], S[k]);
      if (b.Spans(u0, u1) && z[j] >= -b.half - 1e-12 && z[j + 1] <= b.half + 1e-12)
        return static_cast<int>(q);
    }
    return -1;
  };
  const bem3d::ElementBc skin{bem3d::Bc::kNeumann, 0.0, -1};
  for (int k = 0; k < np; ++k) {
    const int t = tag[k];
    for (int j = 0; j + 1 < nz; ++j) {
      const double up = rounded[seg[k]] ? 0.5 * (tilt[j] + tilt[j + 1]) : 0.0;
      const Vec2 n = normal[seg[k]];
      const Vec3 inward(std::cos(up) * n.x(), std::cos(up) * n.y(), -std::sin(up));
      bem3d::ElementBc bc = skin;
      if (hemispheres) {
        if (block_of(k, j) >= 0) continue;
        if (t != model::kSkinTag &&
            std::abs(0.5 * (z[j] + z[j + 1])) < g.electrodes[t - 1].size_m / 2)
          throw InternalError("3-D robot mesh: an electrode's skin outside its square");
      } else if (t != model::kSkinTag) {
        const auto& e = g.electrodes[t - 1];
        const double mid = 0.5 * (z[j] + z[j + 1]);
        if (std::abs(mid) < 0.5 * e.size_m) bc = {bem3d::Bc::kDirichlet, e.potential_V, t - 1};
      }
      add(id(k, j), id(k + 1, j), id(k + 1, j + 1), inward, bc);
      add(id(k, j), id(k + 1, j + 1), id(k, j + 1), inward, bc);
    }
  }
  // Each hemisphere: the skin between its square and its rim (MeshAnnulus in the square's own
  // coordinates, u along the outline and z), then the dome in rings from the rim to the pole.
  for (const Block& b : blocks) {
    const std::string name = "electrode e" + std::to_string(b.electrode + 1);
    std::vector<int> ks;  // the square's piece points, in order along the outline
    for (int k = 0; k < np; ++k) {
      const double u = arc.Offset(S[k], b.c);
      if (b.Spans(u, u)) ks.push_back(k);
    }
    std::sort(ks.begin(), ks.end(),
              [&](int x, int y) { return arc.Offset(S[x], b.c) < arc.Offset(S[y], b.c); });
    int j0 = -1, j1 = -1;
    for (int j = 0; j < nz; ++j) {
      if (std::abs(z[j] + b.half) < 1e-12) j0 = j;
      if (std::abs(z[j] - b.half) < 1e-12) j1 = j;
    }
    if (ks.size() < 2 || j0 < 0 || j1 <= j0)
      throw InternalError(name + ": its square is not on the skin's grid");
    // The loop, counter-clockwise in (u, z): bottom, right side, top, left side.
    std::vector<std::pair<int, int>> loop;
    for (int k : ks) loop.push_back({k, j0});
    for (int j = j0 + 1; j <= j1; ++j) loop.push_back({ks.back(), j});
    for (std::size_t i = ks.size() - 1; i-- > 0;) loop.push_back({ks[i], j1});
    for (int j = j1 - 1; j > j0; --j) loop.push_back({ks.front(), j});
    std::vector<Vec2> loop2;
    for (const auto& [k, j] : loop) loop2.push_back(Vec2(arc.Offset(S[k], b.c), z[j]));
    const int rings = std::max(2, static_cast<int>(std::ceil(0.5 * kPi * b.radius / he - 1e-9)));
    const double step = 0.5 * kPi * b.radius / rings;  // along the dome's meridians
    const bem3d::AnnulusMesh fill = bem3d::MeshAnnulus(loop2, Vec2::Zero(), b.radius, step, 8,
                                                       name + ": the skin's grid around it");
    const Vec3 n3(b.normal.x(), b.normal.y(), 0.0);
    auto on_skin = [&](const Vec2& uz) {
      const Vec2 p = arc.Point(b.c + uz.x());
      return Vec3(p.x(), p.y(), zc + uz.y());
    };
    const int first = static_cast<int>(mesh.vertices.size());
    for (const Vec2& p : fill.points) mesh.vertices.push_back(on_skin(p));
    auto vid = [&](int i) {
      return i >= 0 ? first + i : id(loop[-1 - i].first, loop[-1 - i].second);
    };
    for (const auto& t : fill.triangles) add(vid(t[0]), vid(t[1]), vid(t[2]), -n3, skin);
    // The dome: rings at elevations pi/2 i/rings over the skin's disc, point on the skin at
    // radius a cos(elevation) raised a sin(elevation) along the centre's normal (on a flat
    // side exactly the hemisphere of radius a).
    const bem3d::ElementBc dirichlet{bem3d::Bc::kDirichlet, g.electrodes[b.electrode].potential_V,
                                     b.electrode};
    const Vec3 centre = on_skin(Vec2::Zero());
    std::vector<int> lower;
    std::vector<double> lower_az = fill.azimuths;
    for (std::size_t k = 0; k < fill.azimuths.size(); ++k) lower.push_back(first + k);
    for (int i = 1; i <= rings; ++i) {
      const double elevation = 0.5 * kPi * i / rings;
      const double rho = b.radius * std::cos(elevation), lift = b.radius * std::sin(elevation);
      const int count =
          i == rings ? 1 : std::max(3, static_cast<int>(std::lround(2 * kPi * rho / step)));
      std::vector<int> upper;
      std::vector<double> upper_az;
      for (int q = 0; q < count; ++q) {
        const double phi = 2 * kPi * q / count;
        upper.push_back(static_cast<int>(mesh.vertices.size()));
        upper_az.push_back(phi);
        mesh.vertices.push_back(on_skin(Vec2(rho * std::cos(phi), rho * std::sin(phi))) +
                                lift * n3);
      }
      auto inward = [&](int a, int c, int d) {
        return centre - (mesh.vertices[a] + mesh.vertices[c] + mesh.vertices[d]) / 3.0;
      };
      const int na = static_cast<int>(lower.size()), nb = static_cast<int>(upper.size());
      if (nb == 1) {
        for (int q = 0; q < na; ++q) {
          const int a = lower[q], c = lower[(q + 1) % na];
          add(a, c, upper[0], inward(a, c, upper[0]), dirichlet);
        }
      } else {
        // A zipper by azimuth: advance on the ring whose next vertex comes first.
        auto next_az = [](const std::vector<double>& az, int q) {
          return q + 1 < static_cast<int>(az.size()) ? az[q + 1] : az[0] + 2 * kPi;
        };
        for (int qa = 0, qb = 0; qa < na || qb < nb;) {
          const bool advance_a =
              qb == nb || (qa < na && next_az(lower_az, qa) < next_az(upper_az, qb));
          const int a = lower[qa % na], bb = upper[qb % nb];
          if (advance_a) {
            const int c = lower[(qa + 1) % na];
            add(a, c, bb, inward(a, c, bb), dirichlet);
            ++qa;
          } else {
            const int c = upper[(qb + 1) % nb];
            add(a, c, bb, inward(a, c, bb), dirichlet);
            ++qb;
          }
        }
      }
      lower = upper;
      lower_az = upper_az;
    }
  }
  // The caps: the outline triangulated, then refined to the element size inside (the outline's
  // own pieces are already no longer than h); top and bottom share the triangulation.
  std::vector<Vec2> cap = top_outline;
  std::vector<std::array<int, 3>> tris = Triangulate(top_outline);
  RefineToSize(cap, tris, h);
  std::vector<int> bottom(cap.size()), top(cap.size());
  for (std::size_t k = 0; k < cap.size(); ++k) {
    if (static_cast<int>(k) < np) {
      bottom[k] = id(static_cast<int>(k), 0);
      top[k] = id(static_cast<int>(k), nz - 1);
    } else {
      bottom[k] = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(Vec3(cap[k].x(), cap[k].y(), zc + z.front()));
      top[k] = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(Vec3(cap[k].x(), cap[k].y(), zc + z.back()));
    }
  }
  for (const auto& tri : tris) {
    add(bottom[tri[0]], bottom[tri[1]], bottom[tri[2]], Vec3(0, 0, 1), skin);  // into the body: up
    add(top[tri[0]], top[tri[1]], top[tri[2]], Vec3(0, 0, -1), skin);
  }
  mesh.boundaries[0].count = mesh.size();
  return mesh;
}

}  // namespace efish::electric
