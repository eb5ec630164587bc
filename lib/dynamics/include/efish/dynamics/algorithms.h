// Recursive algorithms on a floating-base chain (Featherstone 2008; Khalil, Gallot, Boyer 2007):
// direct dynamics (articulated-body algorithm, O(n)), inverse dynamics (recursive Newton-Euler
// with a floating base), the joint-space mass matrix (composite-rigid-body algorithm), and
// energy / momentum / centre of mass. All quantities in body coordinates unless stated.
// No gravity: the swimmer is neutrally buoyant and moves in a horizontal plane.
#pragma once

#include "efish/dynamics/chain.h"

namespace efish::dynamics {

/// Joint transforms and body velocities (fills data.X, data.X0, data.v).
void Kinematics(const Model& model, const State& s, Data& data);

/// Direct dynamics: head acceleration data.a0 (d v0/dt in head coordinates) and data.qdd from
/// the joint torques tau and the external wrenches (body coordinates; empty = none).
/// The bodies' `added` inertia is part of their inertia (implicit added mass).
void ForwardDynamics(const Model& model, const State& s, const Eigen::VectorXd& tau,
                     const Wrenches& external, Data& data);

/// Floating-base inverse dynamics: given qdd, the head acceleration a0 that the free motion
/// implies and the joint torques tau that produce qdd.
void InverseDynamics(const Model& model, const State& s, const Eigen::VectorXd& qdd,
                     const Wrenches& external, Data& data, Vec6& a0, Eigen::VectorXd& tau);

/// Generalised inverse dynamics with the head as a 6-DOF joint: the wrench on the head
/// (head coordinates) and the joint torques needed for head acceleration a0 and qdd.
Eigen::VectorXd GeneralizedForces(const Model& model, const State& s, const Vec6& a0,
                                  const Eigen::VectorXd& qdd, const Wrenches& external, Data& data);

/// Mass matrix H ((6 + n) square, head block first) by the composite-rigid-body algorithm.
Eigen::MatrixXd MassMatrix(const Model& model, const State& s, Data& data);

/// Kinetic energy of the bodies including their added inertia [J].
double KineticEnergy(const Model& model, const State& s, Data& data);

/// Total spatial momentum [angular about the world origin; linear] in world coordinates.
Vec6 Momentum(const Model& model, const State& s, Data& data);

/// The fastest rate [1/s] of the joints' PD loop tau = -kp q - kd qd at state s with the head
/// free: the largest |eigenvalue| of [0 I; -kp M^-1 -kd M^-1], M the joints' effective inertia
/// (the Schur complement of the head block of the mass matrix, added inertia included). What an
/// explicit integrator's step must resolve (docs/simulator.md, "The time step").
double JointLoopRate(const Model& model, const State& s, double kp, double kd);

/// The bodies' rigid mass [kg] (no added mass).
double TotalMass(const Model& model);

/// Centre of mass in world coordinates (rigid-body masses only) [m].
Vec3 CenterOfMass(const Model& model, const State& s, Data& data);

/// World pose of body i: rotation (body axes in world coordinates) and origin.
void BodyPose(const State& s, const Data& data, int i, Mat3& R, Vec3& p);

}  // namespace efish::dynamics
