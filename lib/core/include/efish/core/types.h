// Plain value types shared by every module. SI units throughout ([m], [rad]).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace efish {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;

inline constexpr double kPi = std::numbers::pi;

inline double DegToRad(double deg) {
  return deg * kPi / 180.0;
}
inline double RadToDeg(double rad) {
  return rad * 180.0 / kPi;
}

/// z-component of the 2-D cross product a x b.
inline double Cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Rotation of a 2-D vector by +90 degrees (counter-clockwise).
inline Vec2 Perp(const Vec2& v) {
  return {-v.y(), v.x()};
}

/// A rigid placement in the plane: x_world = R(theta) x_local + position.
struct Pose2 {
  Vec2 position = Vec2::Zero();  ///< [m]
  double theta = 0.0;            ///< heading [rad], counter-clockwise from +x

  Mat2 Rotation() const {
    const double c = std::cos(theta), s = std::sin(theta);
    Mat2 r;
    r << c, -s, s, c;
    return r;
  }
  /// Maps a point given in this pose's local frame to the world frame.
  Vec2 Apply(const Vec2& local) const { return Rotation() * local + position; }
  /// Rotates a local direction to the world frame.
  Vec2 ApplyDirection(const Vec2& local) const { return Rotation() * local; }
  /// this * other: first other (local), then this.
  Pose2 Compose(const Pose2& other) const { return {Apply(other.position), theta + other.theta}; }
  Pose2 Inverse() const {
    const Mat2 rt = Rotation().transpose();
    return {-(rt * position), -theta};
  }
};

}  // namespace efish
