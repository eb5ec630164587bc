#include "efish/control/cpg.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "efish/control/pd.h"
#include "efish/core/types.h"

namespace efish::control {
namespace {

TEST(Cpg, AmplitudeFollowsTheCriticallyDampedClosedForm) {
  CpgOptions opt;
  GaitCommand g;
  g.amplitude_rad = 0.4;
  Cpg cpg(opt, g);  // starts at r = 0
  const double dt = 1e-3;
  double worst = 0.0;
  for (int n = 1; n <= 1000; ++n) {
    cpg.Step(dt);
    const double t = n * dt;
    const double exact = 0.4 - 0.4 * (1 + opt.rate * t / 2) * std::exp(-opt.rate * t / 2);
    for (int i = 0; i < 2; ++i) worst = std::max(worst, std::abs(cpg.amplitudes()(i) - exact));
  }
  EXPECT_LT(worst, 1e-10);
}

TEST(Cpg, NeighbourPhaseLagsConvergeToTheWave) {
  for (int joints : {2, 5}) {
    CpgOptions opt;
    opt.joints = joints;
    GaitCommand g;
    g.wave_number = 0.8;
    Cpg cpg(opt, g);
    // Perturb the phases; the coupling must restore the lag 2 pi k / N.
    for (int i = 0; i < 2000; ++i) cpg.Step(1e-3);
    GaitCommand g2 = g;
    g2.wave_number = 0.5;
    cpg.SetCommand(g2);
    for (int i = 0; i < 20000; ++i) cpg.Step(1e-3);
    for (int i = 0; i + 1 < joints; ++i) {
      const double d = std::remainder(cpg.phases()(i + 1) - cpg.phases()(i), 2 * kPi);
      EXPECT_NEAR(d, -2 * kPi * 0.5 / joints, 1e-6) << joints;
    }
  }
}

TEST(Cpg, SteadySetPointsAreOffsetPlusCosine) {
  GaitCommand g;
  g.curvature_rad = 0.2;
  Cpg cpg({}, g);
  for (int i = 0; i < 10000; ++i) cpg.Step(1e-3);
  Eigen::VectorXd q, qdot;
  cpg.SetPoints(q, qdot);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(q(i), -0.2 + g.amplitude_rad * std::cos(cpg.phases()(i)), 1e-9);  // X = -alpha
    EXPECT_NEAR(qdot(i), -g.amplitude_rad * std::sin(cpg.phases()(i)) * 2 * kPi * g.frequency_hz,
                1e-6);
  }
}

TEST(Cpg, AbruptCommandChangesKeepSetPointsAndRatesContinuous) {
  const double dt = 1e-4;
  Cpg cpg({}, GaitCommand{});
  for (int i = 0; i < 30000; ++i) cpg.Step(dt);
  Eigen::VectorXd q0, v0, q1, v1;
  // Largest step-to-step change of q_d and dq_d/dt in steady undulation, for reference.
  double ref_q = 0, ref_v = 0;
  cpg.SetPoints(q0, v0);
  for (int i = 0; i < 2000; ++i) {
    cpg.Step(dt);
    cpg.SetPoints(q1, v1);
    ref_q = std::max(ref_q, (q1 - q0).cwiseAbs().maxCoeff());
    ref_v = std::max(ref_v, (v1 - v0).cwiseAbs().maxCoeff());
    q0 = q1;
    v0 = v1;
  }
  GaitCommand changed{0.7, 1.6, 1.0, 0.4};  // every parameter at once
  cpg.SetCommand(changed);
  double jump_q = 0, jump_v = 0;
  for (int i = 0; i < 50; ++i) {
    cpg.Step(dt);
    cpg.SetPoints(q1, v1);
    jump_q = std::max(jump_q, (q1 - q0).cwiseAbs().maxCoeff());
    jump_v = std::max(jump_v, (v1 - v0).cwiseAbs().maxCoeff());
    q0 = q1;
    v0 = v1;
  }
  // O(dt) changes, a few times the steady ones at most (a jump in nu alone would change
  // dq_d/dt by r sin(theta) 2 pi dnu ~ 2 rad/s in one step).
  EXPECT_LT(jump_q, 5 * ref_q);
  EXPECT_LT(jump_v, 5 * ref_v + 0.05);
  EXPECT_LT(jump_v, 0.1);
}

TEST(Pd, TracksASinusoidAsItsClosedLoopTransferFunctionPredicts) {
  const double I = 6e-3, A = 0.4, w = 2 * kPi * 1.0;
  PdGains gains;
  gains.max_torque = 100.0;  // no saturation in this check
  // I q'' = kp (qd - q) + kd (qd' - q'), qd = A sin(w t): q = A |G| sin(w t + arg G).
  const std::complex<double> s(0.0, w);
  const std::complex<double> G = (gains.kd * s + gains.kp) / (I * s * s + gains.kd * s + gains.kp);
  double q = 0, v = 0;
  const double dt = 1e-4;
  auto acc = [&](double t, double qq, double vv) {
    Eigen::VectorXd tau, qd(1), qdd(1), Q(1), V(1);
    qd << A * std::sin(w * t);
    qdd << A * w * std::cos(w * t);
    Q << qq;
    V << vv;
    PdTorques(gains, qd, qdd, Q, V, tau);
    return tau(0) / I;
  };
  double worst = 0.0;
  for (int n = 0; n < 50000; ++n) {  // 5 s: transients (rate ~ 40 /s) are long gone after 2 s
    const double t = n * dt;
    const double k1v = acc(t, q, v), k1q = v;
    const double k2v = acc(t + dt / 2, q + dt / 2 * k1q, v + dt / 2 * k1v), k2q = v + dt / 2 * k1v;
    const double k3v = acc(t + dt / 2, q + dt / 2 * k2q, v + dt / 2 * k2v), k3q = v + dt / 2 * k2v;
    const double k4v = acc(t + dt, q + dt * k3q, v + dt * k3v), k4q = v + dt * k3v;
    q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (t > 2.0)
      worst = std::max(worst, std::abs(q - A * std::abs(G) * std::sin(w * (t + dt) + std::arg(G))));
  }
  EXPECT_LT(worst, 1e-6);
  // And the tracking error it implies is small: A |1 - G| (degrees).
  EXPECT_LT(RadToDeg(A * std::abs(1.0 - G)), 3.0);
}

// The stage set points are those of the RK4 stage states: stage 0 is SetPoints() before the
// step, stage 3 (the state moved by h along the third stage's slope) agrees with the set points
// after the step to O(h^2), stages 1 and 2 with a half step to O(h^2), and the step itself is
// the plain Step's, bit for bit.
TEST(Cpg, StageSetPointsAreThoseOfTheRk4Stages) {
  GaitCommand g;
  g.curvature_rad = 0.2;
  Cpg a({}, g), b({}, g), half({}, g);
  for (int n = 0; n < 700; ++n) a.Step(1e-3), b.Step(1e-3), half.Step(1e-3);
  Eigen::VectorXd q0, qd0, q1, qd1, qh, qdh;
  for (double h : {1e-2, 5e-3}) {
    StageSetPoints st;
    a.SetPoints(q0, qd0);
    Cpg c = a;
    a.Step(h, st);
    b.Step(h);
    c.Step(0.5 * h);
    c.SetPoints(qh, qdh);
    a.SetPoints(q1, qd1);
    EXPECT_EQ((st[0].q - q0).norm(), 0.0);
    EXPECT_EQ((st[0].q_dot - qd0).norm(), 0.0);
    EXPECT_EQ((a.phases() - b.phases()).norm(), 0.0);
    EXPECT_EQ((a.amplitudes() - b.amplitudes()).norm(), 0.0);
    for (int k : {1, 2}) {
      EXPECT_LT((st[k].q - qh).norm(), 10 * h * h) << k;
      EXPECT_LT((st[k].q_dot - qdh).norm(), 100 * h * h) << k;
      EXPECT_GT((st[k].q - q0).norm(), 0.1 * h) << k;  // they did move
    }
    EXPECT_LT((st[3].q - q1).norm(), 10 * h * h);
    EXPECT_LT((st[3].q_dot - qd1).norm(), 100 * h * h);
  }
}

TEST(Pd, SaturatesTheTorque) {
  PdGains g;
  Eigen::VectorXd tau, z = Eigen::VectorXd::Zero(2), big(2);
  big << 10.0, -10.0;
  PdTorques(g, big, z, z, z, tau);
  EXPECT_DOUBLE_EQ(tau(0), g.max_torque);
  EXPECT_DOUBLE_EQ(tau(1), -g.max_torque);
}

}  // namespace
}  // namespace efish::control
