#include "efish/model/robot_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <sstream>
#include <string>

#include "efish/core/error.h"

namespace efish::model {

void RobotGeometry::Validate() const {
  auto fail = [](const std::string& what) { throw InputError("robot geometry: " + what); };
  if (!(width_m > 0 && length_m > 0 && height_m > 0)) fail("lengths must be positive");
  if (!(width_m < joint1_m && joint1_m < joint2_m && joint2_m < fin_start_m &&
        fin_start_m < length_m)) {
    fail("need width < joint1 < joint2 < fin_start < length (nose radius = width / 2)");
  }
  if (!(fin_thickness_m > 0 && fin_thickness_m < width_m))
    fail("fin thickness must be in (0, width)");
  if (!(arc_segment_m > 0)) fail("arc_segment_m must be positive");
  for (std::size_t i = 0; i < electrodes.size(); ++i) {
    const auto& e = electrodes[i];
    const std::string name = "electrode e" + std::to_string(i + 1);
    if (!(e.size_m > 0)) fail(name + ": size must be positive");
    if (e.side == 0) {
      if (e.size_m > 0.5 * kPi * width_m)
        fail(name + ": a nose electrode must fit on the nose arc");
      continue;
    }
    const double lo = e.arclength_m - e.size_m / 2, hi = e.arclength_m + e.size_m / 2;
    const double r = width_m / 2;
    // Side electrodes must sit on straight skin, clear of the nose and of the joint regions.
    const double margin = r;  // clipping / arcs reach at most ~r from a joint at large angles
    const bool head = lo > r && hi < joint1_m - margin;
    const bool m2 = lo > joint1_m + margin && hi < joint2_m - margin;
    const bool m3 = lo > joint2_m + margin && hi < fin_start_m;
    const bool fin = lo > fin_start_m && hi < length_m;
    if (!(head || m2 || m3 || fin)) fail(name + ": must lie on straight skin away from the joints");
  }
}

namespace {

// A point of the outline and the tag of the segment that starts at it.
struct Mark {
  Vec2 p;
  int tag;
  bool corner = false;
};

// The links' frames: link i's heading and its backbone point origin_i at arclength s0_i (the
// nose cap's centre for the head, the joint axes for the two modules); a point at arclength s
// beside link i lies at origin_i - (s - s0_i) heading_i + lateral Perp(heading_i).
struct LinkFrames {
  std::array<double, 3> theta;
  std::array<Vec2, 3> heading;
  std::array<Vec2, 3> origin;
  std::array<double, 3> s0;
};

LinkFrames Frames(const RobotGeometry& g, const Pose2& nose, const std::array<double, 2>& q) {
  const double r = g.width_m / 2;
  LinkFrames f;
  f.theta = {nose.theta, nose.theta + q[0], nose.theta + q[0] + q[1]};
  for (int i = 0; i < 3; ++i) f.heading[i] = Vec2(std::cos(f.theta[i]), std::sin(f.theta[i]));
  f.origin[0] = nose.position - r * f.heading[0];
  f.origin[1] = nose.position - g.joint1_m * f.heading[0];
  f.origin[2] = f.origin[1] - (g.joint2_m - g.joint1_m) * f.heading[1];
  f.s0 = {r, g.joint1_m, g.joint2_m};
  return f;
}

// The point belongs to the first link whose box (its stretch of arclength, half the width to
// either side) holds it, else to the link whose box is nearest: the nose cap goes with the
// head, a joint's arc with one of its two links, and a bent tail stays with the tail.
BodyPoint OnLink(const RobotGeometry& g, const LinkFrames& f, const Vec2& point) {
  const double r = g.width_m / 2;
  const std::array<double, 4> bounds = {0.0, g.joint1_m, g.joint2_m, g.length_m};
  BodyPoint best;
  double best_out = std::numeric_limits<double>::infinity();
  for (int link = 0; link < 3 && best_out > 0.0; ++link) {  // none is nearer than inside a box
    const Vec2 d = point - f.origin[link];
    const Vec2 local(f.s0[link] - d.dot(f.heading[link]), d.dot(Perp(f.heading[link])));
    const double ds = std::max({bounds[link] - local.x(), local.x() - bounds[link + 1], 0.0});
    const double dl = std::max(std::abs(local.y()) - r, 0.0);
    // hypot(ds, 0) is ds and hypot(0, dl) is dl exactly: the call only where both are out.
    const double out = ds == 0.0 ? dl : dl == 0.0 ? ds : std::hypot(ds, dl);
    if (out < best_out - 1e-12) {
      best = {link, local};
      best_out = out;
    }
  }
  return best;
}

}  // namespace

BodyPoint ToBody(const RobotGeometry& g, const Pose2& nose, const std::array<double, 2>& q,
                 const Vec2& point) {
  return OnLink(g, Frames(g, nose, q), point);
}

std::vector<BodyPoint> ToBody(const RobotGeometry& g, const Pose2& nose,
                              const std::array<double, 2>& q, std::span<const Vec2> points) {
  const LinkFrames f = Frames(g, nose, q);
  std::vector<BodyPoint> out;
  out.reserve(points.size());
  for (const Vec2& p : points) out.push_back(OnLink(g, f, p));
  return out;
}

TaggedPolygon RobotOutline(const RobotGeometry& g, const Pose2& nose,
                           const std::array<double, 2>& q) {
  const double r = g.width_m / 2;
  const LinkFrames frames = Frames(g, nose, q);
  const std::array<double, 3>& theta = frames.theta;
  auto heading = [&](int i) { return frames.heading[i]; };
  const std::array<double, 4> bounds = {r, g.joint1_m, g.joint2_m, g.length_m};  // link ranges
  const std::array<Vec2, 3>& origin = frames.origin;  // at arclength bounds[i] (nose / joint)
  auto side_point = [&](int link, double s, double half_width, int side) {
    const double s0 = link == 0 ? r : bounds[link];
    return Vec2(origin[link] - (s - s0) * heading(link) + side * half_width * Perp(heading(link)));
  };
  auto electrode_tag = [&](int side, double s_mid) {
    for (std::size_t i = 0; i < g.electrodes.size(); ++i) {
      const auto& e = g.electrodes[i];
      if (e.side == side && std::abs(s_mid - e.arclength_m) < e.size_m / 2) {
        return static_cast<int>(i) + 1;
      }
    }
    return kSkinTag;
  };

  // One side, nose (s = r) to tail (s = length). side: +1 left, -1 right.
  auto build_side = [&](int side) {
    std::vector<Mark> out;
    for (int link = 0; link < 3; ++link) {
      const double s_begin = bounds[link], s_end = bounds[link + 1];
      std::vector<double> st = {s_begin, s_end};
      for (const auto& e : g.electrodes) {
        if (e.side != side) continue;
        for (double s : {e.arclength_m - e.size_m / 2, e.arclength_m + e.size_m / 2}) {
          if (s > s_begin && s < s_end) st.push_back(s);
        }
      }
      if (g.fin_start_m > s_begin && g.fin_start_m < s_end) st.push_back(g.fin_start_m);
      std::sort(st.begin(), st.end());
      std::vector<Mark> pts;
      for (std::size_t k = 0; k < st.size(); ++k) {
        const double s = st[k];
        const int tag = k + 1 < st.size() ? electrode_tag(side, 0.5 * (s + st[k + 1])) : kSkinTag;
        if (s == g.fin_start_m) {  // the step down from the module to the fin
          pts.push_back({side_point(link, s, r, side), kSkinTag, true});
          pts.push_back({side_point(link, s, g.fin_thickness_m / 2, side), tag, true});
        } else {
          const double hw = s < g.fin_start_m ? r : g.fin_thickness_m / 2;
          pts.push_back({side_point(link, s, hw, side), tag, s == g.length_m});
        }
      }
      if (link > 0) {  // join with the previous link at joint link-1
        const double rel = q[link - 1];
        const Vec2 J = origin[link];
        const Vec2 la = Perp(heading(link - 1)), lb = Perp(heading(link));
        if (std::abs(rel) * r < 1e-3 * g.arc_segment_m) {
          out.pop_back();  // straight joint (to within a micrometre): A == B
        } else if ((side > 0) == (rel > 0)) {
          // Outer side: arc about the joint axis from A (kept) to B.
          const double a0 = std::atan2(side * la.y(), side * la.x());
          out.back().tag = kSkinTag;
          const int n_arc =
              std::max(1, static_cast<int>(std::ceil(r * std::abs(rel) / g.arc_segment_m)));
          for (int m = 1; m < n_arc; ++m) {
            const double a = a0 + rel * m / n_arc;
            out.push_back({J + r * Vec2(std::cos(a), std::sin(a)), kSkinTag});
          }
        } else {
          // Inner side: both sides meet at X; drop A and B.
          out.pop_back();
          pts.front().p = J + side * r / std::cos(rel / 2) * (la + lb).normalized();
          pts.front().corner = true;
        }
      }
      out.insert(out.end(), pts.begin(), pts.end());
    }
    return out;
  };

  const std::vector<Mark> left = build_side(+1), right = build_side(-1);
  TaggedPolygon poly;
  auto add = [&](const Vec2& p, int tag, bool corner) {
    poly.vertices.push_back(p);
    poly.tags.push_back(tag);
    poly.corners.push_back(corner);
  };
  // Counter-clockwise: left side nose -> tail, tail end, right side tail -> nose, nose arc.
  for (const Mark& m : left) add(m.p, m.tag, m.corner);
  poly.tags.back() = kSkinTag;  // the tail end
  for (std::size_t k = right.size(); k-- > 0;) {
    add(right[k].p, k > 0 ? right[k - 1].tag : kSkinTag, right[k].corner);
  }
  const auto& e2 = g.electrodes[1];
  const double half = e2.side == 0 ? 0.5 * e2.size_m / r : 0.0;
  // Nose arc from -90 to +90 deg relative to the heading, cut uniformly on each of its pieces:
  // [-90, -half], [-half, half] (electrode e2), [half, 90].
  std::vector<double> angles;
  auto cut = [&](double a0, double a1, bool include_start) {
    const int n = std::max(1, static_cast<int>(std::ceil(r * (a1 - a0) / g.arc_segment_m)));
    for (int m = include_start ? 0 : 1; m < n; ++m) angles.push_back(a0 + (a1 - a0) * m / n);
  };
  if (half > 0) {
    cut(-kPi / 2, -half, false);
    cut(-half, half, true);
    cut(half, kPi / 2, true);
  } else {
    cut(-kPi / 2, kPi / 2, false);
  }
  for (std::size_t k = 0; k < angles.size(); ++k) {
    const double a = angles[k];
    const double next = k + 1 < angles.size() ? angles[k + 1] : kPi / 2;
    const bool on_e2 = half > 0 && a >= -half - 1e-12 && next <= half + 1e-12;
    add(origin[0] + r * Vec2(std::cos(theta[0] + a), std::sin(theta[0] + a)), on_e2 ? 2 : kSkinTag,
        false);
  }
  return poly;
}

std::string JointRangeProblem(const std::array<double, 2>& q_rad) {
  for (int i = 0; i < 2; ++i) {
    if (!(std::abs(q_rad[i]) <= DegToRad(kOutlineJointRangeDeg) + 1e-12)) {
      std::ostringstream m;
      m << "joint angle q" << i + 1 << " = " << RadToDeg(q_rad[i]) << " deg is outside the +-"
        << kOutlineJointRangeDeg << " deg the robot's outline is tested for";
      return m.str();
    }
  }
  return "";
}

}  // namespace efish::model
