#include "efish/dynamics/algorithms.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "efish/core/error.h"

namespace efish::dynamics {

namespace {

inline Vec6 Axis6(const Body& b) {
  Vec6 S = Vec6::Zero();
  S.head<3>() = b.axis;
  return S;
}

inline const Vec6& External(const Wrenches& f, std::size_t i) {
  static const Vec6 zero = Vec6::Zero();
  return f.empty() ? zero : f[i];
}

// X^T I X for a motion transform X (parent <- child inertia).
inline Mat6 CongruenceT(const Transform& X, const Mat6& I) {
  const Mat6 M = X.Matrix();
  return M.transpose() * I * M;
}

// RNEA forward pass: body accelerations from the head acceleration a0 and qdd (into d.a), and
// each body's net force I a + v x* I v - f_ext (into d.pA). Kinematics must have run.
void ForwardForces(const Model& model, const State& s, const Vec6& a0, const Eigen::VectorXd& qdd,
                   const Wrenches& f, Data& d) {
  d.a[0] = a0;
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    const Body& b = model.bodies[i];
    if (i > 0) {
      d.a[i] = d.X[i].Apply(d.a[b.parent]) + Axis6(b) * qdd(i - 1) +
               CrossMotion(d.v[i], Axis6(b) * s.qd(i - 1));
    }
    const Mat6 I = b.TotalInertia();
    d.pA[i] = I * d.a[i] + CrossForce(d.v[i], I * d.v[i]) - External(f, i);
  }
}

}  // namespace

void Kinematics(const Model& model, const State& s, Data& d) {
  const std::size_t n = model.bodies.size();
  if (static_cast<std::size_t>(s.q.size()) + 1 != n || s.qd.size() != s.q.size()) {
    throw InternalError("dynamics::Kinematics: state size does not match the model");
  }
  d.X[0] = Transform{};
  d.X0[0] = Transform{};
  d.v[0] = s.v0;
  for (std::size_t i = 1; i < n; ++i) {
    const Body& b = model.bodies[i];
    const Transform XJ{AxisRotation(b.axis, s.q(i - 1)), Vec3::Zero()};
    d.X[i] = XJ * b.tree;
    d.X0[i] = d.X[i] * d.X0[b.parent];
    d.v[i] = d.X[i].Apply(d.v[b.parent]) + Axis6(b) * s.qd(i - 1);
  }
}

void ForwardDynamics(const Model& model, const State& s, const Eigen::VectorXd& tau,
                     const Wrenches& f, Data& d) {
  const std::size_t n = model.bodies.size();
  Kinematics(model, s, d);
  for (std::size_t i = 0; i < n; ++i) {
    const Mat6 I = model.bodies[i].TotalInertia();
    d.IA[i] = I;
    d.pA[i] = CrossForce(d.v[i], I * d.v[i]) - External(f, i);
    d.c[i] = i == 0 ? Vec6::Zero() : CrossMotion(d.v[i], Axis6(model.bodies[i]) * s.qd(i - 1));
  }
  for (std::size_t i = n - 1; i >= 1; --i) {
    const Body& b = model.bodies[i];
    const Vec6 S = Axis6(b);
    d.U[i] = d.IA[i] * S;
    d.D[i] = S.dot(d.U[i]);
    d.u[i] = tau(i - 1) - S.dot(d.pA[i]);
    const Mat6 Ia = d.IA[i] - d.U[i] * d.U[i].transpose() / d.D[i];
    const Vec6 pa = d.pA[i] + Ia * d.c[i] + d.U[i] * (d.u[i] / d.D[i]);
    d.IA[b.parent] += CongruenceT(d.X[i], Ia);
    d.pA[b.parent] += d.X[i].ApplyTransposeForce(pa);
  }
  d.a0 = -d.IA[0].ldlt().solve(d.pA[0]);
  d.a[0] = d.a0;
  for (std::size_t i = 1; i < n; ++i) {
    const Body& b = model.bodies[i];
    const Vec6 ap = d.X[i].Apply(d.a[b.parent]) + d.c[i];
    d.qdd(i - 1) = (d.u[i] - d.U[i].dot(ap)) / d.D[i];
    d.a[i] = ap + Axis6(b) * d.qdd(i - 1);
  }
}

void InverseDynamics(const Model& model, const State& s, const Eigen::VectorXd& qdd,
                     const Wrenches& f, Data& d, Vec6& a0, Eigen::VectorXd& tau) {
  const std::size_t n = model.bodies.size();
  Kinematics(model, s, d);
  // a' = acceleration with a zero head acceleration; IA holds composite inertias, pA forces.
  ForwardForces(model, s, Vec6::Zero(), qdd, f, d);
  for (std::size_t i = 0; i < n; ++i) d.IA[i] = model.bodies[i].TotalInertia();
  for (std::size_t i = n - 1; i >= 1; --i) {
    const int p = model.bodies[i].parent;
    d.IA[p] += CongruenceT(d.X[i], d.IA[i]);
    d.pA[p] += d.X[i].ApplyTransposeForce(d.pA[i]);
  }
  a0 = -d.IA[0].ldlt().solve(d.pA[0]);
  tau.resize(model.joints());
  d.c[0] = a0;  // propagated head acceleration
  for (std::size_t i = 1; i < n; ++i) {
    const Body& b = model.bodies[i];
    d.c[i] = d.X[i].Apply(d.c[b.parent]);
    tau(i - 1) = Axis6(b).dot(d.IA[i] * d.c[i] + d.pA[i]);
  }
}

Eigen::VectorXd GeneralizedForces(const Model& model, const State& s, const Vec6& a0,
                                  const Eigen::VectorXd& qdd, const Wrenches& f, Data& d) {
  const std::size_t n = model.bodies.size();
  Kinematics(model, s, d);
  ForwardForces(model, s, a0, qdd, f, d);
  std::vector<Vec6>& force = d.pA;
  Eigen::VectorXd out(6 + model.joints());
  for (std::size_t i = n - 1; i >= 1; --i) {
    out(5 + i) = Axis6(model.bodies[i]).dot(force[i]);
    force[model.bodies[i].parent] += d.X[i].ApplyTransposeForce(force[i]);
  }
  out.head<6>() = force[0];
  return out;
}

Eigen::MatrixXd MassMatrix(const Model& model, const State& s, Data& d) {
  const std::size_t n = model.bodies.size();
  Kinematics(model, s, d);
  for (std::size_t i = 0; i < n; ++i) d.IA[i] = model.bodies[i].TotalInertia();
  for (std::size_t i = n - 1; i >= 1; --i) {
    d.IA[model.bodies[i].parent] += CongruenceT(d.X[i], d.IA[i]);
  }
  const int N = 6 + model.joints();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(N, N);
  H.topLeftCorner<6, 6>() = d.IA[0];
  for (std::size_t i = 1; i < n; ++i) {
    Vec6 F = d.IA[i] * Axis6(model.bodies[i]);
    const int ci = 5 + static_cast<int>(i);
    H(ci, ci) = Axis6(model.bodies[i]).dot(F);
    std::size_t j = i;
    while (model.bodies[j].parent > 0) {
      F = d.X[j].ApplyTransposeForce(F);
      j = static_cast<std::size_t>(model.bodies[j].parent);
      const int cj = 5 + static_cast<int>(j);
      H(ci, cj) = H(cj, ci) = Axis6(model.bodies[j]).dot(F);
    }
    F = d.X[j].ApplyTransposeForce(F);  // into the head frame
    H.block<6, 1>(0, ci) = F;
    H.block<1, 6>(ci, 0) = F.transpose();
  }
  return H;
}

double KineticEnergy(const Model& model, const State& s, Data& d) {
  Kinematics(model, s, d);
  double e = 0.0;
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    e += 0.5 * d.v[i].dot(model.bodies[i].TotalInertia() * d.v[i]);
  }
  return e;
}

void BodyPose(const State& s, const Data& d, int i, Mat3& R, Vec3& p) {
  // X0[i] maps head coordinates to body i: E = R_i^T R_0, r = origin of i in head coords.
  const Mat3 R0 = s.R();
  R = R0 * d.X0[i].E.transpose();
  p = s.position + R0 * d.X0[i].r;
}

Vec6 Momentum(const Model& model, const State& s, Data& d) {
  Kinematics(model, s, d);
  Vec6 h = Vec6::Zero();
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    Mat3 R;
    Vec3 p;
    BodyPose(s, d, static_cast<int>(i), R, p);
    // World <- body force transform: body i's frame seen from the world (E = R^T, r = p).
    const Transform Xw{R.transpose(), p};
    h += Xw.ApplyTransposeForce(model.bodies[i].TotalInertia() * d.v[i]);
  }
  return h;
}

double TotalMass(const Model& model) {
  double m = 0.0;
  for (const Body& b : model.bodies) m += b.inertia(5, 5);
  return m;
}

Vec3 CenterOfMass(const Model& model, const State& s, Data& d) {
  Kinematics(model, s, d);
  double m = 0.0;
  Vec3 c = Vec3::Zero();
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    const Mat6& I = model.bodies[i].inertia;
    const double mi = I(5, 5);
    if (mi <= 0) continue;
    const Vec3 ci(I(2, 4) / mi, I(0, 5) / mi, I(1, 3) / mi);  // from m [c]x in the top right
    Mat3 R;
    Vec3 p;
    BodyPose(s, d, static_cast<int>(i), R, p);
    c += mi * (p + R * ci);
    m += mi;
  }
  return c / m;
}

double JointLoopRate(const Model& model, const State& s, double kp, double kd) {
  Data data(model);
  const Eigen::MatrixXd H = MassMatrix(model, s, data);
  const int n = model.joints();
  // The joints' effective inertia with the head free: the Schur complement of the head block.
  const Eigen::MatrixXd Hq0 = H.bottomLeftCorner(n, 6);
  const Eigen::MatrixXd M =
      H.bottomRightCorner(n, n) - Hq0 * H.topLeftCorner(6, 6).lu().solve(Hq0.transpose());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  const Eigen::MatrixXd Minv = M.inverse();
  A.bottomLeftCorner(n, n) = -kp * Minv;
  A.bottomRightCorner(n, n) = -kd * Minv;
  const Eigen::EigenSolver<Eigen::MatrixXd> eigen(A, /*computeEigenvectors=*/false);
  double rate = 0.0;
  for (Eigen::Index k = 0; k < eigen.eigenvalues().size(); ++k)
    rate = std::max(rate, std::abs(eigen.eigenvalues()(k)));
  return rate;
}

}  // namespace efish::dynamics
