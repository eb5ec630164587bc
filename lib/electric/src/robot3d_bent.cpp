#include "efish/electric/robot3d_bent.h"

#include <cmath>
#include <sstream>
#include <string>

#include "efish/core/error.h"

namespace efish {

namespace {

// The bend's smoothstep over u in [0, 1] and its derivative.
double Smooth(double u) {
  return u * u * (3.0 - 2.0 * u);
}
double SmoothSlope(double u) {
  return 6.0 * u * (1.0 - u);
}

Vec2 Heading(double t) {
  return Vec2(std::cos(t), std::sin(t));
}
Vec2 Left(double t) {
  return Vec2(-std::sin(t), std::cos(t));
}

}  // namespace

BentRobotMesh3::BentRobotMesh3(const RobotGeometry& geometry, double axis_height_m,
                               const Meshing3& meshing, double bend_half_length_m)
    : g_(geometry), d_(bend_half_length_m > 0 ? bend_half_length_m : 0.75 * geometry.width_m) {
  if (!(bend_half_length_m >= 0))
    throw InputError("3-D bent robot mesh: the bend zones' half length must be positive");
  const double d = d_;
  const double j1 = g_.joint1_m, j2 = g_.joint2_m;
  const auto fail = [&](const std::string& what) {
    std::ostringstream os;
    os << "3-D bent robot mesh: bend zones of half length " << d << " m about the joints (at " << j1
       << " and " << j2 << " m) " << what;
    throw InputError(os.str());
  };
  if (!(j1 - d > 0)) fail("reach the nose");
  if (!(j1 + d < j2 - d)) fail("overlap each other");
  if (!(j2 + d < g_.fin_start_m)) fail("reach the caudal fin");
  for (std::size_t e = 0; e < g_.electrodes.size(); ++e) {
    // A hemisphere's square of skin (3 radii) or a patch: 3/4 of the size on either side.
    const double s = g_.electrodes[e].arclength_m, half = 0.75 * g_.electrodes[e].size_m;
    for (double j : {j1, j2})
      if (std::abs(s - j) < d + half) fail("reach electrode e" + std::to_string(e + 1) + "'s skin");
  }
  straight_ = BuildRobotMesh3(g_, Pose2{Vec2::Zero(), 0.0}, {0.0, 0.0}, axis_height_m, meshing);
  // The nose at the origin heading +x: a vertex at (x, y) is s = -x behind it, y to its left.
  body_.reserve(straight_.vertices.size());
  for (const Vec3& v : straight_.vertices) body_.push_back(Vec2(-v.x(), v.y()));
  const auto link_of = [&](double s) {
    if (s <= j1 - d) return 0;
    if (s >= j1 + d && s <= j2 - d) return 1;
    if (s >= j2 + d) return 2;
    return -1;
  };
  link_.reserve(straight_.triangles.size());
  for (const bem3d::Triangle& t : straight_.triangles) {
    int link = link_of(body_[t.v[0]].x());
    for (int k = 1; k < 3 && link >= 0; ++k)
      if (link_of(body_[t.v[k]].x()) != link) link = -1;
    link_.push_back(link);
  }
}

bem3d::Mesh BentRobotMesh3::At(const Pose2& nose, const std::array<double, 2>& q) const {
  const double d = d_, j1 = g_.joint1_m, j2 = g_.joint2_m;
  const double t0 = nose.theta, t1 = t0 + q[0], t2 = t1 + q[1];
  const Vec2 J1 = nose.position - j1 * Heading(t0);
  const Vec2 J2 = J1 - (j2 - j1) * Heading(t1);
  bem3d::Mesh mesh = straight_;
  for (std::size_t i = 0; i < body_.size(); ++i) {
    const double s = body_[i].x(), y = body_[i].y();
    Vec2 p;
    if (s <= j1 - d) {
      p = nose.position - s * Heading(t0) + y * Left(t0);
    } else if (s >= j1 + d && s <= j2 - d) {
      p = J1 - (s - j1) * Heading(t1) + y * Left(t1);
    } else if (s >= j2 + d) {
      p = J2 - (s - j2) * Heading(t2) + y * Left(t2);
    } else {
      // In joint k's zone: turned about its axis by q_k times the smoothstep.
      const bool first = s < j1 + d;
      const double j = first ? j1 : j2, qk = first ? q[0] : q[1], base = first ? t0 : t1;
      const double u = (s - (j - d)) / (2.0 * d);
      // Along the skin the zone's length is scaled by 1 + y dalpha/ds (the inner side shrinks).
      const double scale = 1.0 + y * qk * SmoothSlope(u) / (2.0 * d);
      if (scale < 0.2) {
        std::ostringstream os;
        os << "3-D bent robot mesh: joint angle q" << (first ? 1 : 2) << " = " << qk * 180.0 / kPi
           << " deg squeezes the inner skin of its bend zone (half length " << d << " m) to "
           << scale << " of its length (at least 0.2)";
        throw InputError(os.str());
      }
      const double a = base + qk * Smooth(u);
      p = (first ? J1 : J2) - (s - j) * Heading(a) + y * Left(a);
    }
    mesh.vertices[i].x() = p.x();
    mesh.vertices[i].y() = p.y();
  }
  return mesh;
}

}  // namespace efish
