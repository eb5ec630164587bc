// Time integration of a chain's state on SE(3) x R^n: RK4 (Runge-Kutta-Munthe-Kaas for the head
// pose, classic RK4 for velocities and joints; the pose is only ever moved by the exponential map
// and the quaternion renormalised, so it never drifts off SO(3)) and the semi-implicit
// (symplectic) Euler scheme (velocities first, then the pose by the exponential of the new twist).
// Forces (torques and external wrenches) come from a callback, so hydrodynamics, controllers
// and the coupled simulator plug in without the integrator knowing them.
#pragma once

#include <functional>

#include "efish/dynamics/algorithms.h"

namespace efish::dynamics {

/// Fills the joint torques and the external wrenches (body coordinates) at time t for state s.
/// `data` holds the kinematics of s (Kinematics() was called) for the callback to use.
using ForceModel = std::function<void(double t, const State& s, const Data& data,
                                      Eigen::VectorXd& tau, Wrenches& external)>;

/// Time derivative of a state: head velocity (body twist), head acceleration, qd, qdd.
struct StateRate {
  Vec6 v0 = Vec6::Zero();
  Vec6 a0 = Vec6::Zero();
  Eigen::VectorXd qd, qdd;
};

enum class Scheme { kRK4, kSymplecticEuler };

class Integrator {
 public:
  Integrator(const Model& model, ForceModel forces, Scheme scheme = Scheme::kRK4);

  /// Advances s from t to t + dt. Does not allocate (after construction).
  void Step(double t, double dt, State& s);
  /// Called with the stage's index (RK4: 0 at t, 1 and 2 at t + dt/2, 3 at t + dt; symplectic
  /// Euler: 0) before each force evaluation of Step, for force models whose inputs are stages of
  /// another RK4 integration run in step (e.g. the CPG's set points, control::StageSetPoints).
  void set_stage_observer(std::function<void(int stage)> observer) {
    stage_observer_ = std::move(observer);
  }
  /// Evaluates the dynamics at (t, s).
  StateRate Rate(double t, const State& s);
  void RateInto(double t, const State& s, StateRate& out);

  const Data& data() const { return data_; }
  const Model& model() const { return model_; }

 private:
  const Model& model_;
  ForceModel forces_;
  std::function<void(int)> stage_observer_;
  Scheme scheme_;
  Data data_;
  Eigen::VectorXd tau_;
  Wrenches external_;
  StateRate k_[4], sum_, stage_rate_;  // RK4 work space
  State stage_;
};

/// out = s + h * rate (out may be s; no allocation when out already has the right sizes).
void AdvanceInto(const State& s, const StateRate& rate, double h, State& out);

/// s + h * rate: the pose moves along the body twist rate.v0 (exponential map), the rest
/// linearly. Used by both schemes.
State Advance(const State& s, const StateRate& rate, double h);

}  // namespace efish::dynamics

namespace efish::dynamics {

/// Prescribed joint motion q(t), qd(t), qdd(t) (kinematically driven joints, e.g. imposed gaits).
struct JointTrajectory {
  std::function<void(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd)> at;
};

/// Integrates the free head of a chain whose joints follow a prescribed trajectory: the head
/// acceleration comes from the floating-base inverse dynamics (hybrid dynamics), the head pose
/// by RKMK4. Also reports the joint torques the motion requires.
class PrescribedIntegrator {
 public:
  PrescribedIntegrator(const Model& model, ForceModel forces, JointTrajectory joints);

  /// Advances the head of s from t to t + dt; s.q, s.qd are set to the trajectory at t + dt.
  void Step(double t, double dt, State& s);
  /// Sets s.q, s.qd to the trajectory at t.
  void SyncJoints(double t, State& s);
  /// Joint torques of the last evaluation.
  const Eigen::VectorXd& torques() const { return tau_out_; }

 private:
  Vec6 HeadAcceleration(double t, const State& s);

  const Model& model_;
  ForceModel forces_;
  JointTrajectory joints_;
  Data data_;
  Eigen::VectorXd tau_, tau_out_, q_, qd_, qdd_;
  Wrenches external_;
};

/// The wrench (head coordinates) that holds the head still while the joints follow `joints` at
/// time t: the negative of the net force the fluid and the body's motion exert on the tether.
Vec6 TetherWrench(const Model& model, const ForceModel& forces, const JointTrajectory& joints,
                  double t, State& s, Data& data);

/// The generalised forces (head wrench in head coordinates, then joint torques) that keep the
/// head at the constant spatial velocity `head_velocity` (head coordinates, angular then linear)
/// while the joints follow `joints` at time t: a towed body. Zero velocity is the tether.
Eigen::VectorXd TowForces(const Model& model, const ForceModel& forces,
                          const JointTrajectory& joints, double t, const Vec6& head_velocity,
                          State& s, Data& data);

}  // namespace efish::dynamics
