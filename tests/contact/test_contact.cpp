// Solid walls: the outline's contact points, and what the contact forces do to a free chain
// thrown at a wall or a cylinder (docs/contact.md).
#include "efish/contact/contact.h"

#include <gtest/gtest.h>

#include <cmath>

#include "efish/core/error.h"
#include "efish/core/polyline.h"
#include "efish/dynamics/algorithms.h"
#include "efish/dynamics/integrator.h"
#include "efish/model/amphibot.h"

namespace efish::contact {
namespace {

// Every vertex of the 2-D outline, straight and bent, has a contact point within the spacing,
// and no contact point lies outside the outline by more than the sagitta of its arcs' chords
// (the points are on the exact arcs).
TEST(Contact, PointsCoverTheOutline) {
  const model::RobotGeometry g;
  const double spacing = 0.004;
  const std::vector<Point> points = OutlinePoints(g, spacing);
  const dynamics::Model model = model::AmphiBotChain(g, 1000.0);
  dynamics::Data data(model);
  for (const std::array<double, 2>& q :
       {std::array<double, 2>{0.0, 0.0}, {0.5, -0.6}, {-0.7, 0.7}}) {
    dynamics::State s = dynamics::State::Zero(model);
    s.q << q[0], q[1];
    dynamics::Kinematics(model, s, data);
    std::vector<Vec2> world;
    for (const Point& p : points) {
      Mat3 R;
      Vec3 o;
      dynamics::BodyPose(s, data, p.body, R, o);
      world.push_back((o + R * p.r).head<2>());
    }
    const TaggedPolygon outline = model::RobotOutline(g, Pose2{Vec2::Zero(), 0.0}, q);
    double worst = 0.0;
    for (const Vec2& v : outline.vertices) {
      double best = 1e9;
      for (const Vec2& w : world) best = std::min(best, (v - w).norm());
      worst = std::max(worst, best);
    }
    EXPECT_LT(worst, spacing) << q[0] << " " << q[1];
    for (const Vec2& w : world) {
      const double sagitta = g.arc_segment_m * g.arc_segment_m / (4 * g.width_m) + 1e-12;
      const bool on = DistanceToPolygon(w, outline.vertices) < sagitta;
      EXPECT_TRUE(on || PointInPolygon(w, outline.vertices))
          << w.transpose() << " off by " << DistanceToPolygon(w, outline.vertices);
    }
  }
  EXPECT_THROW(OutlinePoints(g, 0.0), InputError);
}

struct Throw {
  double e0 = 0, e_end = 0, max_rise = 0, max_depth = 0, min_clearance = 1e9;
  Vec3 p0 = Vec3::Zero(), p_end = Vec3::Zero();  // linear momentum (world)
};

// A free chain (no fluid, no torques) at `start` moving at `velocity` (world), integrated for
// `duration` at dt with the contact forces alone. Energy = kinetic + springs.
// The AmphiBot's chain with the contact forces alone (no fluid, no torques), integrated by RK4.
struct FreeChain {
  const model::RobotGeometry g;
  const dynamics::Model model = model::AmphiBotChain(g, 1000.0);
  const Contact contact;
  dynamics::Integrator integ;
  dynamics::Data data{model};
  FreeChain(const std::optional<model::Shape>& tank, const std::vector<model::Shape>& obstacles,
            const Options& o)
      : contact(OutlinePoints(g), tank, obstacles, o),
        integ(
            model,
            [this](double, const dynamics::State& s, const dynamics::Data& d, Eigen::VectorXd&,
                   dynamics::Wrenches& ext) { contact.AddWrenches(s, d, ext); },
            dynamics::Scheme::kRK4) {}
};

Throw ThrowAt(const std::optional<model::Shape>& tank, const std::vector<model::Shape>& obstacles,
              const Options& o, const Vec2& start, double heading, const Vec2& velocity,
              double duration, double dt) {
  FreeChain chain(tank, obstacles, o);
  const dynamics::Model& model = chain.model;
  const Contact& contact = chain.contact;
  dynamics::Integrator& integ = chain.integ;
  dynamics::Data& data = chain.data;
  dynamics::State s = dynamics::State::Zero(model);
  s.position = Vec3(start.x(), start.y(), 0.0);
  s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(heading, Vec3::UnitZ()));
  s.q << 0.2, -0.2;
  s.v0.tail<3>() = s.R().transpose() * Vec3(velocity.x(), velocity.y(), 0.0);
  s.v0(2) = 0.3;  // a little spin
  s.qd << 1.0, -1.0;
  auto energy = [&] {
    const double ke = dynamics::KineticEnergy(model, s, data);  // leaves data's kinematics at s
    return ke + contact.Energy(s, data);
  };
  Throw out;
  out.e0 = energy();
  out.p0 = dynamics::Momentum(model, s, data).tail<3>();
  double e = out.e0;
  const long n = std::lround(duration / dt);
  for (long k = 0; k < n; ++k) {
    integ.Step(k * dt, dt, s);
    const double e1 = energy();
    out.max_rise = std::max(out.max_rise, e1 - e);
    e = e1;
    const Touch t = contact.Probe(s, data);
    out.max_depth = std::max(out.max_depth, t.depth_m);
    out.min_clearance = std::min(out.min_clearance, t.clearance_m);
  }
  out.e_end = e;
  out.p_end = dynamics::Momentum(model, s, data).tail<3>();
  return out;
}

const model::Shape kTank = model::Shape::Rectangle(Vec2::Zero(), Vec2(1.0, 1.0));

// Undamped and frictionless, a throw at the wall gives back its energy (to the time step's
// error); the body bounces, never crossing the wall; the springs did work (they were pressed).
TEST(Contact, ElasticThrowAtAWallKeepsItsEnergy) {
  Options o;
  o.damping_N_s_m2 = 0.0;
  o.friction = 0.0;
  const Throw t = ThrowAt(kTank, {}, o, Vec2(0.3, 0.0), 0.3, Vec2(0.25, 0.05), 2.0, 1e-4);
  std::printf("elastic: E0 %.6e J, end %.6e J (%.2e), depth %.2f mm, clearance %.2f mm\n", t.e0,
              t.e_end, (t.e_end - t.e0) / t.e0, 1e3 * t.max_depth, 1e3 * t.min_clearance);
  EXPECT_GT(t.max_depth, 5e-4);  // it did reach the wall
  EXPECT_GT(t.min_clearance, 0.0);
  EXPECT_GT(t.p0.x(), 0.0);
  EXPECT_LT(t.p_end.x(), 0.0);  // bounced back
  std::printf("elastic: momentum along the wall %.5f -> %.5f kg m/s\n", t.p0.y(), t.p_end.y());
  // Frictionless, the wall pushes along its normal only: the momentum along it is kept.
  EXPECT_NEAR(t.p_end.y(), t.p0.y(), 1e-6);
  EXPECT_LT(std::abs(t.e_end - t.e0), 1e-4 * t.e0);
}

// Damped, with friction: energy never rises over a step (beyond the scheme's error) and the
// contact takes some away.
TEST(Contact, DampingAndFrictionOnlyTakeEnergy) {
  const Options o;  // the defaults
  for (const Vec2& v : {Vec2(0.25, 0.05), Vec2(0.2, 0.2)}) {
    const Throw t = ThrowAt(kTank, {}, o, Vec2(0.3, 0.0), 0.3, v, 2.0, 1e-4);
    std::printf("damped: E0 %.6e J, end %.6e J, largest rise over a step %.2e J, depth %.2f mm\n",
                t.e0, t.e_end, t.max_rise, 1e3 * t.max_depth);
    EXPECT_GT(t.max_depth, 5e-4);
    EXPECT_GT(t.min_clearance, 0.0);
    // A rise is the scheme's error (the forces only take energy): it falls with the step.
    const Throw finer = ThrowAt(kTank, {}, o, Vec2(0.3, 0.0), 0.3, v, 2.0, 2.5e-5);
    std::printf("damped: largest rise at dt 25 us %.2e J\n", finer.max_rise);
    // (The damping grows from zero at the skin's edge, so the spring's scheme error there is not
    // masked by a damper's jump; a damper giving energy would add ~1e-4 J a step.)
    EXPECT_LT(t.max_rise, 1e-6 * t.e0);
    EXPECT_LT(finer.max_rise, 1e-6 * t.e0);
    if (t.max_rise > 1e-10 * t.e0) {
      EXPECT_LT(finer.max_rise, t.max_rise / 8);
    }
    EXPECT_LT(t.e_end, 0.9 * t.e0);
    std::printf("damped: momentum along the wall %.5f -> %.5f kg m/s\n", t.p0.y(), t.p_end.y());
    // Only friction changes it (it is kept to 1e-6 without, above).
    EXPECT_GT(std::abs(t.p_end.y() - t.p0.y()), 1e-3);
  }
}

// A cylinder is as solid as a wall: thrown sideways at it, the body is pushed back by its curved
// surface (the passive joints take part of the momentum into bending), keeps its energy
// (undamped) and never enters it. With springs a million times softer it goes in: the
// clearance check can fail.
TEST(Contact, CylinderIsSolid) {
  Options o;
  o.damping_N_s_m2 = 0.0;
  o.friction = 0.0;
  const model::Shape post = model::Shape::Circle(Vec2(0.0, 0.12), 0.05);
  const Throw t = ThrowAt(std::nullopt, {post}, o, Vec2(0.2, 0.0), 0.0, Vec2(0.0, 0.2), 1.0, 1e-4);
  std::printf("cylinder: depth %.2f mm, clearance %.2f mm, energy %.2e, momentum y %.4f -> %.4f\n",
              1e3 * t.max_depth, 1e3 * t.min_clearance, (t.e_end - t.e0) / t.e0, t.p0.y(),
              t.p_end.y());
  EXPECT_GT(t.max_depth, 5e-4);
  EXPECT_GT(t.min_clearance, 0.0);
  EXPECT_LT(t.p_end.y(), 0.5 * t.p0.y());
  EXPECT_LT(std::abs(t.e_end - t.e0), 1e-4 * t.e0);
  o.stiffness_N_m2 = 1.0;
  const Throw soft =
      ThrowAt(std::nullopt, {post}, o, Vec2(0.2, 0.0), 0.0, Vec2(0.0, 0.2), 1.0, 1e-4);
  EXPECT_LT(soft.min_clearance, 0.0);
}

// A side impact: the straight body broadside to the right wall at vn, sliding along it at vt,
// friction on, for 0.6 s at dt. Returns the body's velocity along the wall at the end [m/s]
// (from its linear momentum).
double SideImpact(const Options& o, double dt, double vn, double vt) {
  FreeChain chain(kTank, {}, o);
  const dynamics::Model& model = chain.model;
  dynamics::State s = dynamics::State::Zero(model);
  // Nose at (0.44, -0.2) heading -y, the body behind it up to y = 0.19: its left side (x + b/2)
  // is 3.2 cm from the wall at x = 0.5.
  s.position = Vec3(0.44, -0.2, 0.0);
  s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(-kPi / 2, Vec3::UnitZ()));
  s.v0.tail<3>() = s.R().transpose() * Vec3(vn, vt, 0.0);
  const long n = std::lround(0.6 / dt);
  for (long k = 0; k < n; ++k) chain.integ.Step(k * dt, dt, s);
  return dynamics::Momentum(model, s, chain.data)(4) / dynamics::TotalMass(model);
}

// The friction's stiffness mu F_n / v_s is far beyond RK4's reach at 1 ms during an impact
// (F_n ~ 100 N: 4e4 /s), but the friction saturates at mu F_n within the step and the impact
// lasts milliseconds: at the default dt the slide along the wall after side impacts at about
// and twice the swimming speed is that of dt = 25 us to 2.5 mm/s (measured: 0.02-1.7 mm/s).
TEST(Contact, FrictionIsFollowedThroughASideImpactAtTheDefaultTimeStep) {
  const Options o;  // the defaults
  for (double vn : {0.2, 0.4}) {
    for (double vt : {0.03, 0.1}) {
      const double coarse = SideImpact(o, 1e-3, vn, vt), fine = SideImpact(o, 2.5e-5, vn, vt);
      std::printf(
          "side impact at %.2f m/s sliding %.2f m/s: %.3e m/s along the wall at 1 ms, "
          "%.3e at 25 us\n",
          vn, vt, coarse, fine);
      EXPECT_LT(std::abs(coarse - fine), 2.5e-3) << vn << " " << vt;
      EXPECT_LT(std::abs(fine), vt) << "the friction slowed the slide";
    }
  }
}

TEST(Contact, RefusesImpossibleOptions) {
  Options o;
  o.skin_m = 0.0;
  EXPECT_THROW(Contact({}, kTank, {}, o), InputError);
  o = Options{};
  o.friction = -0.1;
  EXPECT_THROW(Contact({}, kTank, {}, o), InputError);
}

}  // namespace
}  // namespace efish::contact
