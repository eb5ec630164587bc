// The 3-D robot with one triangulation for every pose (docs/bem3d.md "One robot mesh for every
// pose"): BuildRobotMesh3's mesh of the straight robot, each vertex then placed at a pose by its
// link's rigid motion, except in a bend zone of half length d about each joint axis, where the
// skin turns about the axis by the joint angle times a smoothstep of the position along it. The
// triangles outside the zones move rigidly with their link, so their mutual BEM entries stay the
// same from pose to pose (what the compressed step keeps: bem3d::CompressedStep).
//
// It differs from BuildRobotMesh3 at a bent pose in the joints' skin only: there the re-meshed
// robot's outer side is an arc about the axis and its inner side a corner, this one's a smooth
// bend over 2 d. At the straight pose both are the same surface.
#pragma once

#include <array>
#include <vector>

#include "efish/electric/robot3d.h"

namespace efish::electric {

class BentRobotMesh3 {
 public:
  /// Throws InputError when the bend zones (half length `bend_half_length_m`, default 0.75 of
  /// the body's width) overlap each other, an electrode's skin or the fin, or reach the nose.
  BentRobotMesh3(const model::RobotGeometry& geometry, double axis_height_m,
                 const Meshing3& meshing, double bend_half_length_m = 0.0);
  /// The same from the straight robot's mesh as BuildRobotMesh3 made it (nose at the origin,
  /// heading +x, joints straight): for a caller that has it already.
  BentRobotMesh3(const model::RobotGeometry& geometry, bem3d::Mesh straight,
                 double bend_half_length_m = 0.0);

  /// The mesh at a pose: the straight mesh's triangles and boundaries, its vertices moved.
  /// Throws InputError when a joint angle squeezes the inner skin of a bend zone to less than a
  /// fifth of its length.
  bem3d::Mesh At(const Pose2& nose, const std::array<double, 2>& joints) const;

  /// Per triangle: the link (0 head, 1 middle module, 2 tail module) it moves rigidly with, or
  /// -1 (a triangle with a vertex inside a bend zone).
  const std::vector<int>& rigid_link() const { return link_; }
  double bend_half_length_m() const { return d_; }

 private:
  int LinkOf(double s) const;  // the link rigid at arclength s, or -1 (in a bend zone)

  model::RobotGeometry g_;
  double d_ = 0.0;
  bem3d::Mesh straight_;
  std::vector<Vec2> body_;  // per vertex: arclength behind the nose, lateral offset (left)
  std::vector<int> link_;
};

}  // namespace efish::electric
