// Solid walls and objects (docs/contact.md): a penalty contact between the robot's outline and
// the scene's exact shapes (the tank's walls, the objects' sections). The outline is sampled
// into points fixed in the chain's bodies; a point closer to a wall than the skin feels a normal
// force proportional to how far it is in the skin (a spring, whose energy is Energy()) plus a
// damper that grows with the depth (Hunt and Crossley), never pulling, and a regularised Coulomb
// friction against its sliding. The robot
// swims level, so the forces lie in the horizontal plane.
#pragma once

#include <optional>
#include <vector>

#include "efish/core/rules.h"
#include "efish/dynamics/chain.h"
#include "efish/model/robot_geometry.h"
#include "efish/model/scene.h"

namespace efish::contact {

struct Options {
  double stiffness_N_m2 = 1e6;  ///< normal force per metre of outline per metre in the skin
  /// Normal damping per metre of outline at the skin's full depth [N s / m^2]; a point at depth
  /// delta feels c delta / skin (it grows from zero where the point enters the skin).
  double damping_N_s_m2 = 1.5e3;
  double friction = 0.3;         ///< Coulomb coefficient (0: frictionless)
  double skin_m = 0.003;         ///< forces act within this distance of a wall [m]
  double slip_speed_m_s = 1e-3;  ///< friction reaches its Coulomb value above this slip
  /// The scenario keys (in `simulation`, docs/scenario.md).
  template <class V>
  void Visit(V& v) {
    v("contact_stiffness_N_m2", stiffness_N_m2, schema::Positive());
    v("contact_damping_N_s_m2", damping_N_s_m2, schema::NonNegative());
    v("contact_friction", friction, schema::NonNegative());
    v("contact_skin_m", skin_m, schema::Positive());
  }
};

/// A point of the outline fixed in a body of the chain: its body, position (body frame) and the
/// length of outline it stands for [m].
struct Point {
  int body = 0;
  Vec3 r = Vec3::Zero();
  double length_m = 0.0;
};

/// The AmphiBot's outline (RobotOutline) as points in the chain's bodies (AmphiBotChain: head
/// frame at the nose, the modules' at their joints, x forward): the nose arc, both sides of each
/// link (the fin's thinner), the tail end, and a circle of the body's half width about each
/// joint axis (the outer side of a bent joint follows it). At most `spacing_m` apart.
std::vector<Point> OutlinePoints(const model::RobotGeometry& geometry, double spacing_m = 0.004);

/// What the contact forces did at one state.
struct Touch {
  int shape = -1;            ///< the shape pressed hardest (-1: none; 0: the tank, k: obstacle k-1)
  double depth_m = 0.0;      ///< the deepest point's depth in the skin [m]
  double clearance_m = 0.0;  ///< the smallest signed distance of a point to a wall (< 0: across)
  double normal_force_N = 0;  ///< sum of the normal forces
};

class Contact {
 public:
  /// `tank`: water inside (none: unbounded); `obstacles`: water outside.
  Contact(std::vector<Point> points, std::optional<model::Shape> tank,
          std::vector<model::Shape> obstacles, Options options);

  /// Adds the contact wrenches (body coordinates, about the body origins) at the state whose
  /// kinematics `data` holds (dynamics::Kinematics was called). Does not allocate. Returns the
  /// shape of the deepest point in the skin (as Touch::shape: 0 the tank, k obstacle k-1), -1
  /// when no point is: a touch between two probes is seen where the forces act.
  int AddWrenches(const dynamics::State& s, const dynamics::Data& data,
                  dynamics::Wrenches& out) const;
  /// The springs' energy [J] (the conservative part of the forces).
  double Energy(const dynamics::State& s, const dynamics::Data& data) const;
  /// The contact at the state of `data`.
  Touch Probe(const dynamics::State& s, const dynamics::Data& data) const;

  const Options& options() const { return options_; }
  const std::vector<Point>& points() const { return points_; }

 private:
  // Calls f(point, world position, outward-to-water normal, signed distance, shape index) for
  // every point within the skin (or, with all = true, near any shape).
  template <class F>
  void ForEachNear(const dynamics::State& s, const dynamics::Data& data, bool all, F&& f) const;

  std::vector<Point> points_;
  std::vector<model::Shape> shapes_;  // the tank first (if any), then the obstacles
  bool has_tank_;
  std::vector<double> body_radius_;  // points' largest distance from their body's origin
  Options options_;
};

}  // namespace efish::contact
