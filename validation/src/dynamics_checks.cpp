#include "efish/validation/dynamics_checks.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "efish/core/convergence.h"
#include "efish/dynamics/algorithms.h"
#include "efish/dynamics/integrator.h"

namespace efish::validation {

using dynamics::Mat6;
using dynamics::Vec6;

namespace {

double U(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

Mat3 RandomRotation(std::mt19937& rng) {
  Eigen::Quaterniond q(U(rng, -1, 1), U(rng, -1, 1), U(rng, -1, 1), U(rng, -1, 1));
  return q.normalized().toRotationMatrix();
}

Mat6 RandomInertia(std::mt19937& rng, double mass) {
  const Mat3 R = RandomRotation(rng);
  const Vec3 size(U(rng, 0.05, 0.3), U(rng, 0.05, 0.3), U(rng, 0.05, 0.3));
  const Mat3 Ic = R * dynamics::BoxInertia(mass, size) * R.transpose();
  return dynamics::SpatialInertia(
      mass, Vec3(U(rng, -0.1, 0.1), U(rng, -0.1, 0.1), U(rng, -0.1, 0.1)), Ic);
}

// Sinusoidal joint torques, the same for every check that needs torques.
dynamics::ForceModel SinusoidalTorques(int joints, const Eigen::VectorXd& amplitude) {
  return [joints, amplitude](double t, const dynamics::State&, const dynamics::Data&,
                             Eigen::VectorXd& tau, dynamics::Wrenches&) {
    for (int i = 0; i < joints; ++i)
      tau(i) = amplitude(i) * std::sin((2.0 + 0.7 * i) * t + 0.3 * i);
  };
}

double StateDistance(const dynamics::State& a, const dynamics::State& b) {
  double d = (a.q - b.q).cwiseAbs().maxCoeff();
  d = std::max(d, (a.qd - b.qd).cwiseAbs().maxCoeff());
  d = std::max(d, (a.v0 - b.v0).cwiseAbs().maxCoeff());
  d = std::max(d, (a.position - b.position).cwiseAbs().maxCoeff());
  d = std::max(d, (a.R() - b.R()).cwiseAbs().maxCoeff());
  return d;
}

dynamics::State Integrate(const dynamics::Model& model, dynamics::State s,
                          const dynamics::ForceModel& f, double T, double dt,
                          dynamics::Scheme scheme) {
  dynamics::Integrator integ(model, f, scheme);
  const int steps = static_cast<int>(std::lround(T / dt));
  for (int k = 0; k < steps; ++k) integ.Step(k * dt, dt, s);
  return s;
}

double ObservedOrder(const dynamics::Model& model, const dynamics::State& s0,
                     const dynamics::ForceModel& f, dynamics::Scheme scheme,
                     const std::vector<double>& dts) {
  const double T = 1.0;
  const dynamics::State ref = Integrate(model, s0, f, T, dts.back() / 8.0, dynamics::Scheme::kRK4);
  ConvergenceStudy study;
  for (double dt : dts) study.Add(dt, StateDistance(Integrate(model, s0, f, T, dt, scheme), ref));
  return study.PairwiseOrders().back();
}

}  // namespace

dynamics::Model RandomChain(int links, std::mt19937& rng) {
  dynamics::Model m;
  dynamics::Body base;
  base.name = "base";
  base.inertia = RandomInertia(rng, U(rng, 1.0, 3.0));
  m.bodies.push_back(base);
  for (int i = 1; i <= links; ++i) {
    dynamics::Body b;
    b.name = "link" + std::to_string(i);
    b.parent = i - 1;
    b.tree = dynamics::Transform{RandomRotation(rng),
                                 Vec3(U(rng, -0.2, 0.2), U(rng, -0.2, 0.2), U(rng, -0.2, 0.2))};
    b.axis = Vec3(U(rng, -1, 1), U(rng, -1, 1), U(rng, -1, 1)).normalized();
    b.inertia = RandomInertia(rng, U(rng, 0.3, 2.0));
    m.bodies.push_back(b);
  }
  m.Validate();
  return m;
}

dynamics::State RandomState(const dynamics::Model& model, std::mt19937& rng, double speed) {
  dynamics::State s = dynamics::State::Zero(model);
  s.orientation = Eigen::Quaterniond(RandomRotation(rng));
  s.position = Vec3(U(rng, -1, 1), U(rng, -1, 1), U(rng, -1, 1));
  for (int k = 0; k < 6; ++k) s.v0(k) = speed * U(rng, -1, 1);
  for (int i = 0; i < model.joints(); ++i) {
    s.q(i) = U(rng, -1, 1);
    s.qd(i) = speed * U(rng, -1, 1);
  }
  return s;
}

DynamicsReport CheckDynamics(const std::string& name, const dynamics::Model& model, bool planar,
                             unsigned seed) {
  std::mt19937 rng(seed);
  DynamicsReport r;
  r.model = name;
  const int n = model.joints();
  dynamics::Data data(model);
  // Torques scaled to each joint's own inertia (about 0.1 rad/s^2 of joint acceleration), so
  // that every model moves by a fraction of a radian rather than spinning.
  Eigen::VectorXd torque;
  {
    const Eigen::MatrixXd H = dynamics::MassMatrix(model, dynamics::State::Zero(model), data);
    torque = 0.1 * H.diagonal().tail(n);
  }
  auto planar_state = [&](double speed) {
    dynamics::State s = RandomState(model, rng, speed);
    if (planar) {
      s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(U(rng, -3, 3), Vec3::UnitZ()));
      s.position.z() = 0;
      s.v0(0) = s.v0(1) = s.v0(5) = 0;
    }
    return s;
  };

  // 1-2. Round trip and ABA against the mass matrix.
  for (int trial = 0; trial < 20; ++trial) {
    const dynamics::State s = RandomState(model, rng);
    dynamics::Wrenches f(model.bodies.size());
    for (auto& w : f) {
      for (int k = 0; k < 6; ++k) w(k) = U(rng, -1, 1);
    }
    Eigen::VectorXd qdd(n), tau;
    for (int i = 0; i < n; ++i) qdd(i) = U(rng, -2, 2);
    Vec6 a0;
    dynamics::InverseDynamics(model, s, qdd, f, data, a0, tau);
    dynamics::ForwardDynamics(model, s, tau, f, data);
    r.roundtrip_error = std::max({r.roundtrip_error, (data.qdd - qdd).cwiseAbs().maxCoeff(),
                                  (data.a0 - a0).cwiseAbs().maxCoeff()});
    const Eigen::MatrixXd H = dynamics::MassMatrix(model, s, data);
    const Eigen::VectorXd C =
        dynamics::GeneralizedForces(model, s, Vec6::Zero(), Eigen::VectorXd::Zero(n), f, data);
    Eigen::VectorXd rhs = -C;
    rhs.tail(n) += tau;
    const Eigen::VectorXd acc = H.partialPivLu().solve(rhs);
    dynamics::ForwardDynamics(model, s, tau, f, data);
    Eigen::VectorXd aba(6 + n);
    aba << data.a0, data.qdd;
    r.aba_vs_crba_error = std::max(
        r.aba_vs_crba_error, (aba - acc).cwiseAbs().maxCoeff() / (1.0 + acc.cwiseAbs().maxCoeff()));
    r.mass_symmetry_error =
        std::max(r.mass_symmetry_error, (H - H.transpose()).cwiseAbs().maxCoeff());
    const double emin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues().minCoeff();
    r.mass_min_eigenvalue = trial == 0 ? emin : std::min(r.mass_min_eigenvalue, emin);
  }

  // 3. Vacuum, zero torques, 10 s.
  {
    const dynamics::State s0 = planar_state(1.0);
    const double e0 = dynamics::KineticEnergy(model, s0, data);
    const Vec6 h0 = dynamics::Momentum(model, s0, data);
    const dynamics::State s1 = Integrate(model, s0, {}, 10.0, 1e-3, dynamics::Scheme::kRK4);
    r.energy_drift = std::abs(dynamics::KineticEnergy(model, s1, data) - e0) / e0;
    r.momentum_drift = (dynamics::Momentum(model, s1, data) - h0).norm() / h0.norm();
  }
  // 4. Observed orders (with torques so that every term is exercised).
  {
    const dynamics::State s0 = planar_state(1.0);
    const auto f = SinusoidalTorques(n, torque);
    r.rk4_order = ObservedOrder(model, s0, f, dynamics::Scheme::kRK4, {0.04, 0.02, 0.01, 0.005});
    r.symplectic_order = ObservedOrder(model, s0, f, dynamics::Scheme::kSymplecticEuler,
                                       {0.004, 0.002, 0.001, 0.0005});
  }
  // 5. Work = change of kinetic energy, with torques.
  {
    dynamics::State s = planar_state(0.5);
    const auto f = SinusoidalTorques(n, torque);
    dynamics::Integrator integ(model, f, dynamics::Scheme::kRK4);
    const double dt = 5e-4, T = 2.0;
    const double e0 = dynamics::KineticEnergy(model, s, data);
    auto power = [&](double t, const dynamics::State& st) {
      Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
      dynamics::Wrenches none;
      f(t, st, data, tau, none);
      return tau.dot(st.qd);
    };
    double work = 0.0, gross = 0.0, p_prev = power(0.0, s);
    const int steps = static_cast<int>(std::lround(T / dt));
    for (int k = 0; k < steps; ++k) {
      integ.Step(k * dt, dt, s);
      const double p = power((k + 1) * dt, s);
      work += 0.5 * dt * (p_prev + p);
      gross += 0.5 * dt * (std::abs(p_prev) + std::abs(p));
      p_prev = p;
    }
    r.work_energy_error = std::abs(dynamics::KineticEnergy(model, s, data) - e0 - work) / gross;
  }
  // 6. From rest, internal torques only: the centre of mass does not move.
  {
    dynamics::State s = planar_state(0.0);
    s.v0.setZero();
    s.qd.setZero();
    const auto f = SinusoidalTorques(n, torque);
    dynamics::Integrator integ(model, f, dynamics::Scheme::kRK4);
    const Vec3 c0 = dynamics::CenterOfMass(model, s, data);
    const double dt = 1e-3;
    for (int k = 0; k < 2000; ++k) {
      integ.Step(k * dt, dt, s);
      r.com_drift_m = std::max(r.com_drift_m, (dynamics::CenterOfMass(model, s, data) - c0).norm());
    }
  }
  // 7. Planar chain, planar forces: stays planar.
  if (planar) {
    dynamics::State s = planar_state(1.0);
    const auto f = SinusoidalTorques(n, torque);
    dynamics::Integrator integ(model, f, dynamics::Scheme::kRK4);
    r.planarity_error = 0.0;
    const double dt = 1e-3;
    for (int k = 0; k < 10000; ++k) {
      integ.Step(k * dt, dt, s);
      const Mat3 R = s.R();
      r.planarity_error =
          std::max({r.planarity_error, std::abs(s.v0(0)), std::abs(s.v0(1)), std::abs(s.v0(5)),
                    std::abs(s.position.z()), std::abs(R(2, 0)), std::abs(R(2, 1))});
    }
  }
  return r;
}

std::vector<Verdict> Verdicts(const DynamicsReport& r) {
  const std::string m = r.model + ": ";
  std::vector<Verdict> v = {Below(m + "round trip", r.roundtrip_error, 1e-10),
                            Below(m + "ABA vs CRBA", r.aba_vs_crba_error, 1e-10),
                            Below(m + "H symmetry", r.mass_symmetry_error, 1e-12),
                            Above(m + "H min eigenvalue", r.mass_min_eigenvalue, 0.0),
                            Below(m + "energy drift 10 s", r.energy_drift, 1e-8),
                            Below(m + "momentum drift 10 s", r.momentum_drift, 1e-8),
                            Above(m + "RK4 order", r.rk4_order, 3.9),
                            Above(m + "semi-implicit Euler order", r.symplectic_order, 0.9),
                            Below(m + "work - energy", r.work_energy_error, 1e-6),
                            Below(m + "COM drift [m]", r.com_drift_m, 1e-10)};
  if (r.planarity_error >= 0) v.push_back(Below(m + "planarity", r.planarity_error, 1e-12));
  return v;
}

nlohmann::json ToJson(const DynamicsReport& r) {
  nlohmann::json verdicts = VerdictsJson(Verdicts(r));
  return {{"model", r.model},
          {"verdicts", verdicts["verdicts"]},
          {"pass", verdicts["pass"]},
          {"roundtrip_error", r.roundtrip_error},
          {"aba_vs_crba_error", r.aba_vs_crba_error},
          {"mass_symmetry_error", r.mass_symmetry_error},
          {"mass_min_eigenvalue", r.mass_min_eigenvalue},
          {"energy_drift_10s", r.energy_drift},
          {"momentum_drift_10s", r.momentum_drift},
          {"rk4_order", r.rk4_order},
          {"symplectic_euler_order", r.symplectic_order},
          {"work_energy_error", r.work_energy_error},
          {"com_drift_m", r.com_drift_m},
          {"planarity_error",
           r.planarity_error < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.planarity_error)}};
}

std::string ToMarkdown(const std::vector<DynamicsReport>& reports) {
  std::ostringstream os;
  os << "# Dynamics verification report\n\n"
     << "Vacuum (no fluid), no gravity. Round trip: ABA(RNEA(qdd)) against qdd and the head "
        "acceleration, 20 random states with random external wrenches. ABA vs CRBA: "
        "H^-1 (tau - C), relative. Drifts: zero torques, random initial velocities, 10 s, RK4 "
        "dt = 1 ms. Orders: pairwise at the finest pair, 1 s with sinusoidal torques against a "
        "fine RK4 reference. Work: |dE - W| / int |P| dt over 2 s (trapezoid, dt = 0.5 ms). COM: "
        "from rest with internal torques only, 2 s.\n\n";
  os << "| check | target |";
  for (const auto& r : reports) os << " " << r.model << " |";
  os << "\n|---|---|";
  for (std::size_t i = 0; i < reports.size(); ++i) os << "---|";
  os << "\n";
  auto row = [&](const char* name, const char* target, auto get) {
    os << "| " << name << " | " << target << " |";
    for (const auto& r : reports) {
      const double v = get(r);
      os << " ";
      if (v < 0) {
        os << "n/a";
      } else {
        os << std::setprecision(3) << v;
      }
      os << " |";
    }
    os << "\n";
  };
  row("round trip", "< 1e-10", [](const DynamicsReport& r) { return r.roundtrip_error; });
  row("ABA vs CRBA", "< 1e-10", [](const DynamicsReport& r) { return r.aba_vs_crba_error; });
  row("H symmetry", "< 1e-12", [](const DynamicsReport& r) { return r.mass_symmetry_error; });
  row("H min eigenvalue", "> 0", [](const DynamicsReport& r) { return r.mass_min_eigenvalue; });
  row("energy drift 10 s", "< 1e-8", [](const DynamicsReport& r) { return r.energy_drift; });
  row("momentum drift 10 s", "< 1e-8", [](const DynamicsReport& r) { return r.momentum_drift; });
  row("RK4 order", "> 3.9", [](const DynamicsReport& r) { return r.rk4_order; });
  row("semi-implicit Euler order", "> 0.9",
      [](const DynamicsReport& r) { return r.symplectic_order; });
  row("work - energy", "< 1e-6", [](const DynamicsReport& r) { return r.work_energy_error; });
  row("COM drift [m]", "< 1e-10", [](const DynamicsReport& r) { return r.com_drift_m; });
  row("planarity", "< 1e-12", [](const DynamicsReport& r) { return r.planarity_error; });
  std::vector<Verdict> all;
  for (const auto& r : reports) {
    for (Verdict& v : Verdicts(r)) all.push_back(std::move(v));
  }
  os << VerdictsMarkdown(all);
  return os.str();
}

}  // namespace efish::validation
