// 6-D spatial algebra in Featherstone's conventions (Rigid Body Dynamics Algorithms, 2008):
// motion vectors m = [omega; v], force vectors f = [n; f] (angular part first), Plucker
// transforms X (motion) and X^* = X^-T (force), spatial inertias. docs/conventions.md.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "efish/core/types.h"

namespace efish::dynamics {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// Skew-symmetric matrix: Skew(a) b = a x b.
inline Mat3 Skew(const Vec3& a) {
  Mat3 s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

/// Motion cross product matrix: crm(v) m = v x m.
inline Mat6 Crm(const Vec6& v) {
  Mat6 c = Mat6::Zero();
  const Mat3 w = Skew(v.head<3>()), u = Skew(v.tail<3>());
  c.topLeftCorner<3, 3>() = w;
  c.bottomLeftCorner<3, 3>() = u;
  c.bottomRightCorner<3, 3>() = w;
  return c;
}

/// Force cross product matrix: crf(v) f = v x* f = -crm(v)^T f.
inline Mat6 Crf(const Vec6& v) {
  return -Crm(v).transpose();
}

/// v x m (motion) without forming matrices.
inline Vec6 CrossMotion(const Vec6& v, const Vec6& m) {
  Vec6 r;
  r.head<3>() = v.head<3>().cross(m.head<3>());
  r.tail<3>() = v.head<3>().cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
  return r;
}

/// v x* f (force).
inline Vec6 CrossForce(const Vec6& v, const Vec6& f) {
  Vec6 r;
  r.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  r.tail<3>() = v.head<3>().cross(f.tail<3>());
  return r;
}

/// A Plucker transform from frame A to frame B, given by the rotation E (A coordinates -> B
/// coordinates) and the position r of B's origin in A coordinates.
struct Transform {
  Mat3 E = Mat3::Identity();
  Vec3 r = Vec3::Zero();

  /// Motion vector in A -> in B.
  Vec6 Apply(const Vec6& m) const {
    Vec6 out;
    out.head<3>() = E * m.head<3>();
    out.tail<3>() = E * (m.tail<3>() - r.cross(m.head<3>()));
    return out;
  }
  /// Force vector in B -> in A (X^T f).
  Vec6 ApplyTransposeForce(const Vec6& f) const {
    Vec6 out;
    const Vec3 n = E.transpose() * f.head<3>(), fl = E.transpose() * f.tail<3>();
    out.head<3>() = n + r.cross(fl);
    out.tail<3>() = fl;
    return out;
  }
  /// The 6x6 motion transform matrix.
  Mat6 Matrix() const {
    Mat6 X = Mat6::Zero();
    X.topLeftCorner<3, 3>() = E;
    X.bottomRightCorner<3, 3>() = E;
    X.bottomLeftCorner<3, 3>() = -E * Skew(r);
    return X;
  }
  /// this * other: first other (A -> B), then this (B -> C).
  Transform operator*(const Transform& o) const { return {E * o.E, o.r + o.E.transpose() * r}; }
  Transform Inverse() const { return {E.transpose(), -(E * r)}; }
};

/// Rotation by angle q about unit axis a, as the coordinate transform E (frame rotated by +q).
inline Mat3 AxisRotation(const Vec3& axis, double q) {
  return Eigen::AngleAxisd(q, axis).toRotationMatrix().transpose();
}

/// The spatial inertia of a rigid body of mass m, centre of mass c (body coordinates) and
/// rotational inertia Ic about the centre of mass.
inline Mat6 SpatialInertia(double m, const Vec3& c, const Mat3& Ic) {
  Mat6 I;
  const Mat3 cx = Skew(c);
  I.topLeftCorner<3, 3>() = Ic + m * cx * cx.transpose();
  I.topRightCorner<3, 3>() = m * cx;
  I.bottomLeftCorner<3, 3>() = m * cx.transpose();
  I.bottomRightCorner<3, 3>() = m * Mat3::Identity();
  return I;
}

/// Inertia of a uniform box of mass m and edge lengths (lx, ly, lz) about its centre.
inline Mat3 BoxInertia(double m, const Vec3& size) {
  const Vec3 s2 = size.cwiseProduct(size);
  return (m / 12.0) * Vec3(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()).asDiagonal();
}

}  // namespace efish::dynamics
