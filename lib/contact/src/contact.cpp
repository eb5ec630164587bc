#include "efish/contact/contact.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "efish/core/error.h"
#include "efish/dynamics/algorithms.h"

namespace efish::contact {

std::vector<Point> OutlinePoints(const model::RobotGeometry& g, double spacing) {
  g.Validate();
  if (!(spacing > 0)) throw InputError("contact: the outline's point spacing must be positive");
  const double r = g.width_m / 2;
  std::vector<Point> out;
  // Body i's frame is at arclength origin[i] behind the nose, x forward: x = origin - s.
  const double origin[3] = {0.0, g.joint1_m, g.joint2_m};
  const double begin[3] = {r, g.joint1_m, g.joint2_m};
  const double end[3] = {g.joint1_m, g.joint2_m, g.length_m};
  auto add = [&](int body, double x, double y, double length) {
    out.push_back({body, Vec3(x, y, 0.0), length});
  };
  // A straight piece from arclength s0 to s1 at half width hw on both sides.
  auto sides = [&](int body, double s0, double s1, double hw) {
    const int n = std::max(1, static_cast<int>(std::ceil((s1 - s0) / spacing)));
    const double h = (s1 - s0) / n;
    for (int k = 0; k <= n; ++k) {
      const double s = s0 + k * h;
      const double w = (k == 0 || k == n) ? 0.5 * h : h;
      for (int side : {+1, -1}) add(body, origin[body] - s, side * hw, w);
    }
  };
  // An arc of radius r about (cx, 0) in body `body`'s frame, angles a0..a1.
  auto arc = [&](int body, double cx, double a0, double a1) {
    const int n = std::max(2, static_cast<int>(std::ceil(r * (a1 - a0) / spacing)));
    const double h = r * (a1 - a0) / n;
    for (int k = 0; k <= n; ++k) {
      const double a = a0 + (a1 - a0) * k / n;
      add(body, cx + r * std::cos(a), r * std::sin(a), (k == 0 || k == n) ? 0.5 * h : h);
    }
  };
  arc(0, -r, -0.5 * kPi, 0.5 * kPi);  // the nose
  for (int b = 0; b < 3; ++b) {
    const double s1 = std::min(end[b], g.fin_start_m);
    sides(b, begin[b], s1, r);
    if (end[b] > g.fin_start_m) {
      sides(b, g.fin_start_m, end[b], g.fin_thickness_m / 2);
      add(b, origin[b] - end[b], 0.0, g.fin_thickness_m);  // the tail end
    }
    if (b > 0) arc(b, 0.0, -kPi, kPi);  // about the joint axis
  }
  return out;
}

Contact::Contact(std::vector<Point> points, std::optional<model::Shape> tank,
                 std::vector<model::Shape> obstacles, Options options)
    : points_(std::move(points)), has_tank_(tank.has_value()), options_(options) {
  if (!(options_.stiffness_N_m2 > 0) || !(options_.damping_N_s_m2 >= 0) ||
      !(options_.friction >= 0) || !(options_.skin_m > 0) || !(options_.slip_speed_m_s > 0)) {
    throw InputError(
        "contact: stiffness, skin and slip speed must be positive, damping and friction >= 0");
  }
  if (tank) shapes_.push_back(std::move(*tank));
  for (model::Shape& o : obstacles) shapes_.push_back(std::move(o));
  for (const Point& p : points_) {
    if (p.body < 0) throw InputError("contact: a point's body index is negative");
    if (static_cast<std::size_t>(p.body) >= body_radius_.size()) body_radius_.resize(p.body + 1);
    body_radius_[p.body] = std::max(body_radius_[p.body], p.r.head<2>().norm());
  }
}

template <class F>
void Contact::ForEachNear(const dynamics::State& s, const dynamics::Data& data, bool all,
                          F&& f) const {
  const double skin = options_.skin_m;
  for (std::size_t b = 0; b < body_radius_.size(); ++b) {
    Mat3 R;
    Vec3 o;
    dynamics::BodyPose(s, data, static_cast<int>(b), R, o);
    const Vec2 origin = o.head<2>();
    for (std::size_t k = 0; k < shapes_.size(); ++k) {
      const model::Shape& shape = shapes_[k];
      const bool water_inside = has_tank_ && k == 0;
      // No point of this body can be within the skin: skip it (a cheap bound per body).
      const bool inside = shape.Contains(origin);
      if (inside == water_inside &&
          shape.DistanceToBoundary(origin) > body_radius_[b] + skin + (all ? 0.05 : 0.0)) {
        continue;
      }
      for (const Point& p : points_) {
        if (p.body != static_cast<int>(b)) continue;
        const Vec2 x = origin + (R * p.r).head<2>();
        const model::Shape::Nearest near = shape.NearestBoundary(x);
        const double outward = (x - near.point).dot(near.outward);  // > 0 outside the shape
        const double sd = water_inside ? -outward : outward;        // > 0 in the water
        if (!all && sd >= skin) continue;
        const Vec2 n = water_inside ? Vec2(-near.outward) : near.outward;  // into the water
        f(p, R, x, n, sd, static_cast<int>(k));
      }
    }
  }
}

int Contact::AddWrenches(const dynamics::State& s, const dynamics::Data& data,
                         dynamics::Wrenches& out) const {
  const Options& o = options_;
  int deepest = -1;
  double deepest_sd = o.skin_m;
  ForEachNear(
      s, data, false,
      [&](const Point& p, const Mat3& R, const Vec2&, const Vec2& n, double sd, int k) {
        if (sd < deepest_sd) {
          deepest_sd = sd;
          deepest = k;
        }
        const dynamics::Vec6& v = data.v[p.body];
        const Vec3 vb = v.tail<3>() + v.head<3>().cross(p.r);  // body coordinates
        const Vec2 vw = (R * vb).head<2>();
        const double vn = vw.dot(n);  // > 0: leaving the wall
        const double depth = o.skin_m - sd;
        // The damping grows with the depth (Hunt and Crossley): no jump in the force where
        // a point enters the skin, so that RK4 converges through an impact.
        const double fn = std::max(
            0.0, p.length_m * depth * (o.stiffness_N_m2 - o.damping_N_s_m2 / o.skin_m * vn));
        const Vec2 vt = vw - vn * n;
        const Vec2 ft = -o.friction * fn /
                        std::sqrt(vt.squaredNorm() + o.slip_speed_m_s * o.slip_speed_m_s) * vt;
        const Vec2 fw = fn * n + ft;
        const Vec3 fb = R.transpose() * Vec3(fw.x(), fw.y(), 0.0);
        dynamics::Vec6& w = out[p.body];
        w.head<3>() += p.r.cross(fb);
        w.tail<3>() += fb;
      });
  if (deepest >= 0 && !has_tank_) ++deepest;  // 0 is the tank's even without one
  return deepest;
}

double Contact::Energy(const dynamics::State& s, const dynamics::Data& data) const {
  double e = 0.0;
  ForEachNear(s, data, false,
              [&](const Point& p, const Mat3&, const Vec2&, const Vec2&, double sd, int) {
                const double depth = options_.skin_m - sd;
                e += 0.5 * options_.stiffness_N_m2 * p.length_m * depth * depth;
              });
  return e;
}

Touch Contact::Probe(const dynamics::State& s, const dynamics::Data& data) const {
  Touch t;
  t.clearance_m = std::numeric_limits<double>::infinity();
  std::vector<double> force(shapes_.size(), 0.0);
  ForEachNear(s, data, true,
              [&](const Point& p, const Mat3&, const Vec2&, const Vec2&, double sd, int k) {
                t.clearance_m = std::min(t.clearance_m, sd);
                const double depth = options_.skin_m - sd;
                if (depth <= 0) return;
                t.depth_m = std::max(t.depth_m, depth);
                force[k] += options_.stiffness_N_m2 * p.length_m * depth;
              });
  for (std::size_t k = 0; k < force.size(); ++k) {
    t.normal_force_N += force[k];
    if (force[k] > 0 && (t.shape < 0 || force[k] > force[t.shape])) t.shape = static_cast<int>(k);
  }
  if (t.shape >= 0 && !has_tank_) ++t.shape;  // 0 is the tank's even without one
  return t;
}

}  // namespace efish::contact
