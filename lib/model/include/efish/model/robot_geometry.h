// The 2-D outline of the Electro-AmphiBot (docs/physics.md section 1; lengths are the documented
// assumptions, overridable): a chain of three links (head, m2, m3 + caudal fin) joined by two
// revolute joints, with five electrodes on its skin. The outline is the offset of the backbone:
// at each joint the outer side follows an arc about the joint axis, the inner side is clipped
// where the two links' sides meet, so the contour stays simple over the whole joint range.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "efish/core/polyline.h"
#include "efish/core/rules.h"
#include "efish/core/types.h"

namespace efish::model {

struct ElectrodeSpec {
  double arclength_m;  ///< centre position: distance behind the nose along the backbone [m]
  double size_m;       ///< length along the skin [m]
  int side;            ///< +1 left, -1 right, 0 nose (front)
  double potential_V;
};

struct RobotGeometry {
  double length_m = 0.390;  ///< nose to tail tip
  double width_m = 0.040;   ///< module width in the swimming plane
  double height_m = 0.057;  ///< module height (for hydrodynamics)
  double joint1_m = 0.150;  ///< joint axes behind the nose
  double joint2_m = 0.240;
  double fin_start_m = 0.310;  ///< where the caudal fin begins
  double fin_thickness_m = 0.004;
  /// The 3-D body only: radius of the rounded top and bottom edges of the head and the two
  /// modules (a quarter circle joins each side to the cap); the caudal fin keeps square edges.
  /// 0 gives square edges. Not a dimension the paper gives (docs/bem3d.md). Checked by the 3-D
  /// mesher (and the 3-D scenario), not by Validate: the 2-D model does not use it.
  double edge_radius_m = 0.010;
  /// e1 left, e2 nose, e3 right (measurement, -5 V), e4 left fin, e5 right fin (discharge, +5 V).
  std::array<ElectrodeSpec, 5> electrodes = {{{0.065, 0.015, +1, -5.0},
                                              {0.0, 0.015, 0, -5.0},
                                              {0.065, 0.015, -1, -5.0},
                                              {0.350, 0.015, +1, +5.0},
                                              {0.350, 0.015, -1, +5.0}}};
  double arc_segment_m = 0.004;  ///< longest chord of the polygonal nose and joint arcs [m]

  /// Throws InputError naming the field when the description is impossible.
  void Validate() const;

  /// The body's dimensions as scenario keys (`robot.body`, docs/scenario.md). The electrodes are
  /// the scenario's own list (`robot.electrodes`, with their sides by name), the arcs' chord a
  /// meshing constant: neither is a key here.
  template <class V>
  void Visit(V& v) {
    v("length_m", length_m, schema::Positive());
    v("width_m", width_m, schema::Positive());
    v("height_m", height_m, schema::Positive());
    v("joint1_m", joint1_m, schema::Positive());
    v("joint2_m", joint2_m, schema::Positive());
    v("fin_start_m", fin_start_m, schema::Positive());
    v("fin_thickness_m", fin_thickness_m, schema::Positive());
    v("edge_radius_m", edge_radius_m, schema::NonNegative());
  }
};

/// The joint range over which the outline is tested to stay a simple contour that meshes
/// (tests/sim/test_electric_scene.cpp): |q1|, |q2| <= 90 deg (it folds onto itself from
/// about 105 deg with both joints bent the same way). Outside it the outline is not
/// known to be valid, so the scenario, `efish currents` and the electric service refuse it.
inline constexpr double kOutlineJointRangeDeg = 90.0;

/// Joint angles outside that range: the rule broken ("joint angle q1 = 100 deg is outside the
/// +-90 deg ..."), empty when inside. Scenarios and lab data refuse them alike.
std::string JointRangeProblem(const std::array<double, 2>& q_rad);

/// Tag of the skin between electrodes; electrode i (0-based) has tag i + 1.
inline constexpr int kSkinTag = 0;

/// The outline for the nose pose (position of the nose tip, heading) and joint angles
/// (q_i = heading of link i minus heading of link i-1, counter-clockwise positive).
/// Vertices run counter-clockwise; segment tags are kSkinTag or electrode id + 1; the genuine
/// corners (fin step, tail end, inner side of a bent joint) are flagged for mesh grading.
TaggedPolygon RobotOutline(const RobotGeometry& geometry, const Pose2& nose,
                           const std::array<double, 2>& joints);

/// Where a point of the outline sits on the body: its link (0 head, 1 middle module, 2 tail
/// module; the one whose stretch of the backbone it lies beside) and its coordinates in that
/// link's frame (arclength s behind the nose tip along the straight robot, and the signed
/// distance to the left of the backbone). A point rigid with its link keeps these as the robot
/// moves; the fast electric step uses them to recognise the same piece of skin at two steps.
struct BodyPoint {
  int link = 0;
  Vec2 local = Vec2::Zero();  ///< (s, lateral) [m]
};
BodyPoint ToBody(const RobotGeometry& geometry, const Pose2& nose,
                 const std::array<double, 2>& joints, const Vec2& point);
/// The same for many points of one pose (the link frames computed once).
std::vector<BodyPoint> ToBody(const RobotGeometry& geometry, const Pose2& nose,
                              const std::array<double, 2>& joints, std::span<const Vec2> points);

}  // namespace efish::model
