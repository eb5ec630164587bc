#include "efish/electric/robot3d_bent.h"

#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "efish/core/error.h"

namespace efish::electric {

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

BentRobotMesh3::BentRobotMesh3(const model::RobotGeometry& geometry, double axis_height_m,
                               const Meshing3& meshing, double bend_half_length_m)
    : BentRobotMesh3(
          geometry,
          BuildRobotMesh3(geometry, Pose2{Vec2::Zero(), 0.0}, {0.0, 0.0}, axis_height_m, meshing),
          bend_half_length_m) {}

BentRobotMesh3::BentRobotMesh3(const model::RobotGeometry& geometry, bem3d::Mesh straight,
                               double bend_half_length_m)
    : g_(geometry),
      d_(bend_half_length_m > 0 ? bend_half_length_m : 0.75 * geometry.width_m),
      straight_(std::move(straight)) {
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
  // The nose at the origin heading +x: a vertex at (x, y) is s = -x behind it, y to its left.
  body_.reserve(straight_.vertices.size());
  for (const Vec3& v : straight_.vertices) body_.push_back(Vec2(-v.x(), v.y()));
  link_.reserve(straight_.triangles.size());
  for (const bem3d::Triangle& t : straight_.triangles) {
    int link = LinkOf(body_[t.v[0]].x());
    for (int k = 1; k < 3 && link >= 0; ++k)
      if (LinkOf(body_[t.v[k]].x()) != link) link = -1;
    link_.push_back(link);
  }
}

int BentRobotMesh3::LinkOf(double s) const {
  const double j1 = g_.joint1_m, j2 = g_.joint2_m;
  if (s <= j1 - d_) return 0;
  if (s >= j1 + d_ && s <= j2 - d_) return 1;
  if (s >= j2 + d_) return 2;
  return -1;
}

bem3d::Mesh BentRobotMesh3::At(const Pose2& nose, const std::array<double, 2>& q) const {
  const double d = d_;
  // Each link's origin on the backbone (the nose, then the joint axes), its arclength there and
  // its heading.
  const std::array<double, 3> start = {0.0, g_.joint1_m, g_.joint2_m};
  const std::array<double, 3> heading = {nose.theta, nose.theta + q[0], nose.theta + q[0] + q[1]};
  std::array<Vec2, 3> origin;
  origin[0] = nose.position;
  for (int k = 1; k < 3; ++k)
    origin[k] = origin[k - 1] - (start[k] - start[k - 1]) * Heading(heading[k - 1]);
  bem3d::Mesh mesh = straight_;
  for (std::size_t i = 0; i < body_.size(); ++i) {
    const double s = body_[i].x(), y = body_[i].y();
    int link = LinkOf(s);
    double a = 0.0;  // the heading of the skin's frame here
    if (link >= 0) {
      a = heading[link];
    } else {
      // In joint k's zone: turned about its axis by q_k times the smoothstep.
      link = s < g_.joint1_m + d ? 1 : 2;
      const double qk = q[link - 1];
      const double u = (s - (start[link] - d)) / (2.0 * d);
      // Along the skin the zone's length is scaled by 1 + y dalpha/ds (the inner side shrinks).
      const double scale = 1.0 + y * qk * SmoothSlope(u) / (2.0 * d);
      if (scale < 0.2) {
        std::ostringstream os;
        os << "3-D bent robot mesh: joint angle q" << link << " = " << qk * 180.0 / kPi
           << " deg squeezes the inner skin of its bend zone (half length " << d << " m) to "
           << scale << " of its length (at least 0.2)";
        throw InputError(os.str());
      }
      a = heading[link - 1] + qk * Smooth(u);
    }
    const Vec2 p = origin[link] - (s - start[link]) * Heading(a) + y * Left(a);
    mesh.vertices[i].x() = p.x();
    mesh.vertices[i].y() = p.y();
  }
  return mesh;
}

}  // namespace efish::electric
