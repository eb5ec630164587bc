// A floating-base serial chain (the swimmer): body 0 (the head) has 6 free degrees of freedom,
// bodies 1..n hang from their parent by revolute joints. Model (immutable) / Data (work space,
// preallocated: the algorithms do not allocate) split.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "efish/dynamics/spatial.h"

namespace efish::dynamics {

struct Body {
  std::string name;
  int parent = -1;              ///< -1 for the floating base (body 0), else a lower index
  Transform tree;               ///< parent frame -> joint frame at q = 0
  Vec3 axis = Vec3::UnitZ();    ///< revolute joint axis in the body frame (unit)
  Mat6 inertia = Mat6::Zero();  ///< rigid-body spatial inertia in the body frame
  Mat6 added = Mat6::Zero();    ///< extra inertia (fluid added mass), symmetric PSD, body frame

  Mat6 TotalInertia() const { return inertia + added; }
};

struct Model {
  std::vector<Body> bodies;  ///< body 0 = floating base

  int joints() const { return static_cast<int>(bodies.size()) - 1; }
  /// Checks parents, axes and inertias; throws InputError naming the body.
  void Validate() const;
};

/// The state of the chain. The head's pose is world <- head: position p and rotation R
/// (columns = head axes in world coordinates), kept as a unit quaternion; v0 is the head's
/// spatial velocity in head coordinates (body twist).
struct State {
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Vec3 position = Vec3::Zero();
  Vec6 v0 = Vec6::Zero();
  Eigen::VectorXd q, qd;

  static State Zero(const Model& model);
  Mat3 R() const { return orientation.toRotationMatrix(); }
};

/// Work space of the algorithms (sized for one model).
struct Data {
  explicit Data(const Model& model);
  std::vector<Transform> X;   ///< parent -> body i at the current q
  std::vector<Transform> X0;  ///< head -> body i
  std::vector<Vec6> v, a, c, pA, U;
  std::vector<Mat6> IA;
  std::vector<double> D, u;
  Vec6 a0 = Vec6::Zero();  ///< head spatial acceleration (output of ABA)
  Eigen::VectorXd qdd;     ///< joint accelerations (output of ABA)
};

/// External (fluid) wrenches, one per body, in body coordinates [N m, N].
using Wrenches = std::vector<Vec6>;

}  // namespace efish::dynamics
