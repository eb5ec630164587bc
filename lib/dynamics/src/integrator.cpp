#include "efish/dynamics/integrator.h"

#include <cmath>

namespace efish::dynamics {

namespace {

// SE(3) exponential of a body twist xi = [omega; v] * h: rotation increment and the
// translation in the start frame.
void ExpTwist(const Vec6& xi, Mat3& dR, Vec3& dp) {
  const Vec3 w = xi.head<3>(), v = xi.tail<3>();
  const double th = w.norm();
  const Mat3 W = Skew(w);
  if (th < 1e-8) {
    dR = Mat3::Identity() + W + 0.5 * W * W;
    dp = (Mat3::Identity() + 0.5 * W + W * W / 6.0) * v;
    return;
  }
  const double a = std::sin(th) / th, b = (1 - std::cos(th)) / (th * th),
               c = (th - std::sin(th)) / (th * th * th);
  dR = Mat3::Identity() + a * W + b * W * W;
  dp = (Mat3::Identity() + b * W + c * W * W) * v;
}

}  // namespace

void AdvanceInto(const State& s, const StateRate& r, double h, State& out) {
  Mat3 dR;
  Vec3 dp;
  ExpTwist(h * r.v0, dR, dp);
  const Mat3 R = s.R();
  const Vec3 position = s.position + R * dp;
  out.orientation = Eigen::Quaterniond(R * dR).normalized();
  out.position = position;
  out.v0 = s.v0 + h * r.a0;
  out.q = s.q + h * r.qd;  // same sizes: no allocation after the first call
  out.qd = s.qd + h * r.qdd;
}

State Advance(const State& s, const StateRate& r, double h) {
  State out = s;
  AdvanceInto(s, r, h, out);
  return out;
}

Integrator::Integrator(const Model& model, ForceModel forces, Scheme scheme)
    : model_(model), forces_(std::move(forces)), scheme_(scheme), data_(model) {
  const int n = model.joints();
  tau_ = Eigen::VectorXd::Zero(n);
  external_.assign(model.bodies.size(), Vec6::Zero());
  for (StateRate* r : {&k_[0], &k_[1], &k_[2], &k_[3], &sum_, &stage_rate_}) {
    r->qd = r->qdd = Eigen::VectorXd::Zero(n);
  }
  stage_ = State::Zero(model);
}

void Integrator::RateInto(double t, const State& s, StateRate& out) {
  tau_.setZero();
  for (auto& f : external_) f.setZero();
  if (forces_) {
    Kinematics(model_, s, data_);
    forces_(t, s, data_, tau_, external_);
  }
  ForwardDynamics(model_, s, tau_, external_, data_);
  out.v0 = s.v0;
  out.a0 = data_.a0;
  out.qd = s.qd;
  out.qdd = data_.qdd;
}

StateRate Integrator::Rate(double t, const State& s) {
  StateRate r;
  RateInto(t, s, r);
  return r;
}

void Integrator::Step(double t, double dt, State& s) {
  auto at_stage = [this](int k) {
    if (stage_observer_) stage_observer_(k);
  };
  if (scheme_ == Scheme::kSymplecticEuler) {
    at_stage(0);
    RateInto(t, s, k_[0]);
    s.v0 += dt * k_[0].a0;
    s.qd += dt * k_[0].qdd;
    stage_rate_.v0 = s.v0;  // the pose moves with the new velocities
    stage_rate_.a0.setZero();
    stage_rate_.qd = s.qd;
    stage_rate_.qdd.setZero();
    AdvanceInto(s, stage_rate_, dt, s);
    return;
  }
  // Runge-Kutta-Munthe-Kaas of order 4 for the pose (g' = g xi, body twist xi), classic RK4
  // for the Euclidean part (v0, q, qd). The stage twists are pulled back to the Lie algebra at s
  // by dexp^-1_{-u}(xi) = xi + [u, xi]/2 + [u, [u, xi]]/12 (enough for order 4).
  auto dexpinv = [](const Vec6& u, const Vec6& xi) {
    const Vec6 b1 = CrossMotion(u, xi);
    return Vec6(xi + 0.5 * b1 + CrossMotion(u, b1) / 12.0);
  };
  // Stage state: s moved by the twist u and by c dt along the previous stage's rates.
  auto stage = [&](const Vec6& u, double c, const StateRate& prev) -> const State& {
    stage_rate_.v0 = u / (c * dt);  // so that the advance applies exactly the twist u
    stage_rate_.a0 = prev.a0;
    stage_rate_.qd = prev.qd;
    stage_rate_.qdd = prev.qdd;
    AdvanceInto(s, stage_rate_, c * dt, stage_);
    return stage_;
  };
  StateRate &k1 = k_[0], &k2 = k_[1], &k3 = k_[2], &k4 = k_[3];
  at_stage(0);
  RateInto(t, s, k1);
  const Vec6 K1 = dt * k1.v0;
  const Vec6 u2 = 0.5 * K1;
  at_stage(1);
  RateInto(t + 0.5 * dt, stage(u2, 0.5, k1), k2);
  const Vec6 K2 = dt * dexpinv(u2, k2.v0);
  const Vec6 u3 = 0.5 * K2;
  at_stage(2);
  RateInto(t + 0.5 * dt, stage(u3, 0.5, k2), k3);
  const Vec6 K3 = dt * dexpinv(u3, k3.v0);
  at_stage(3);
  RateInto(t + dt, stage(K3, 1.0, k3), k4);
  const Vec6 K4 = dt * dexpinv(K3, k4.v0);
  sum_.v0 = (K1 + 2 * K2 + 2 * K3 + K4) / (6.0 * dt);
  sum_.a0 = (k1.a0 + 2 * k2.a0 + 2 * k3.a0 + k4.a0) / 6.0;
  sum_.qd = (k1.qd + 2 * k2.qd + 2 * k3.qd + k4.qd) / 6.0;
  sum_.qdd = (k1.qdd + 2 * k2.qdd + 2 * k3.qdd + k4.qdd) / 6.0;
  AdvanceInto(s, sum_, dt, s);
}

}  // namespace efish::dynamics

namespace efish::dynamics {

PrescribedIntegrator::PrescribedIntegrator(const Model& model, ForceModel forces,
                                           JointTrajectory joints)
    : model_(model), forces_(std::move(forces)), joints_(std::move(joints)), data_(model) {
  const int n = model.joints();
  tau_ = tau_out_ = q_ = qd_ = qdd_ = Eigen::VectorXd::Zero(n);
  external_.assign(model.bodies.size(), Vec6::Zero());
}

void PrescribedIntegrator::SyncJoints(double t, State& s) {
  joints_.at(t, q_, qd_, qdd_);
  s.q = q_;
  s.qd = qd_;
}

Vec6 PrescribedIntegrator::HeadAcceleration(double t, const State& s_in) {
  State s = s_in;
  joints_.at(t, q_, qd_, qdd_);
  s.q = q_;
  s.qd = qd_;
  tau_.setZero();
  for (auto& f : external_) f.setZero();
  if (forces_) {
    Kinematics(model_, s, data_);
    forces_(t, s, data_, tau_, external_);
  }
  Vec6 a0;
  InverseDynamics(model_, s, qdd_, external_, data_, a0, tau_out_);
  return a0;
}

void PrescribedIntegrator::Step(double t, double dt, State& s) {
  auto dexpinv = [](const Vec6& u, const Vec6& xi) {
    const Vec6 b1 = CrossMotion(u, xi);
    return Vec6(xi + 0.5 * b1 + CrossMotion(u, b1) / 12.0);
  };
  auto head = [&](const Vec6& u, const Vec6& dv) {  // s advanced by twist u, velocity dv
    StateRate r;
    r.v0 = u;
    r.a0 = dv;
    r.qd = Eigen::VectorXd::Zero(s.q.size());
    r.qdd = r.qd;
    return Advance(s, r, 1.0);
  };
  const Vec6 a1 = HeadAcceleration(t, s);
  const Vec6 K1 = dt * s.v0;
  const State s2 = head(0.5 * K1, 0.5 * dt * a1);
  const Vec6 a2 = HeadAcceleration(t + 0.5 * dt, s2);
  const Vec6 K2 = dt * dexpinv(0.5 * K1, s2.v0);
  const State s3 = head(0.5 * K2, 0.5 * dt * a2);
  const Vec6 a3 = HeadAcceleration(t + 0.5 * dt, s3);
  const Vec6 K3 = dt * dexpinv(0.5 * K2, s3.v0);
  const State s4 = head(K3, dt * a3);
  const Vec6 a4 = HeadAcceleration(t + dt, s4);
  const Vec6 K4 = dt * dexpinv(K3, s4.v0);
  s = head((K1 + 2 * K2 + 2 * K3 + K4) / 6.0, dt * (a1 + 2 * a2 + 2 * a3 + a4) / 6.0);
  SyncJoints(t + dt, s);
}

Vec6 TetherWrench(const Model& model, const ForceModel& forces, const JointTrajectory& joints,
                  double t, State& s, Data& data) {
  return TowForces(model, forces, joints, t, Vec6::Zero(), s, data).head<6>();
}

Eigen::VectorXd TowForces(const Model& model, const ForceModel& forces,
                          const JointTrajectory& joints, double t, const Vec6& head_velocity,
                          State& s, Data& data) {
  const int n = model.joints();
  Eigen::VectorXd q(n), qd(n), qdd(n), tau = Eigen::VectorXd::Zero(n);
  joints.at(t, q, qd, qdd);
  s.q = q;
  s.qd = qd;
  s.v0 = head_velocity;
  Wrenches external(model.bodies.size(), Vec6::Zero());
  if (forces) {
    Kinematics(model, s, data);
    forces(t, s, data, tau, external);
  }
  return GeneralizedForces(model, s, Vec6::Zero(), qdd, external, data);
}

}  // namespace efish::dynamics
