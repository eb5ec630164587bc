// The dynamics checks of docs/physics.md section 3 on the AmphiBot chain and a random 10-link
// chain.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "efish/dynamics/algorithms.h"
#include "efish/dynamics/integrator.h"
#include "efish/model/amphibot.h"
#include "efish/validation/dynamics_checks.h"
#include "efish_testing.h"

namespace efish::validation {
namespace {

const DynamicsReport& AmphiBot() {
  static const DynamicsReport r =
      CheckDynamics("amphibot", model::AmphiBotChain(model::RobotGeometry{}, 1000.0), true);
  return r;
}
const DynamicsReport& Random10() {
  static const DynamicsReport r = [] {
    std::mt19937 rng(3);
    return CheckDynamics("random10", RandomChain(10, rng), false);
  }();
  return r;
}

// The verdicts `efish validate dynamics` exits on: every check of both chains meets its bound, and
// a report with one value broken (or not a number) fails that check alone, by name.
TEST(Dynamics, VerdictsPassAndABrokenValueFailsByName) {
  for (const auto* r : {&AmphiBot(), &Random10()}) {
    EXPECT_TRUE(Failures(Verdicts(*r)).empty()) << r->model << ": " << Failures(Verdicts(*r))[0];
  }
  DynamicsReport broken = AmphiBot();
  broken.roundtrip_error = 1e-6;
  std::vector<std::string> failed = Failures(Verdicts(broken));
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0], "amphibot: round trip = 1e-06 (needs < 1e-10)");
  broken = AmphiBot();
  broken.rk4_order = std::nan("");
  failed = Failures(Verdicts(broken));
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0], "amphibot: RK4 order = nan (needs > 3.9)");
  EXPECT_FALSE(VerdictsJson(Verdicts(broken))["pass"].get<bool>());
  EXPECT_NE(ToMarkdown({broken}).find("1 of 11 checks miss their bounds"), std::string::npos);
}

TEST(Dynamics, InverseThenForwardRoundTrips) {
  EXPECT_LT(AmphiBot().roundtrip_error, 1e-10);
  EXPECT_LT(Random10().roundtrip_error, 1e-10);
}

TEST(Dynamics, AbaEqualsTheMassMatrixSolution) {
  for (const auto* r : {&AmphiBot(), &Random10()}) {
    EXPECT_LT(r->aba_vs_crba_error, 1e-10) << r->model;
    EXPECT_LT(r->mass_symmetry_error, 1e-12) << r->model;
    EXPECT_GT(r->mass_min_eigenvalue, 0.0) << r->model;
  }
}

TEST(Dynamics, VacuumConservesEnergyAndMomentum) {
  for (const auto* r : {&AmphiBot(), &Random10()}) {
    EXPECT_LT(r->energy_drift, 1e-8) << r->model;
    EXPECT_LT(r->momentum_drift, 1e-8) << r->model;
  }
}

TEST(Dynamics, IntegratorsReachTheirOrders) {
  for (const auto* r : {&AmphiBot(), &Random10()}) {
    EXPECT_GT(r->rk4_order, 3.9) << r->model;
    EXPECT_GT(r->symplectic_order, 0.9) << r->model;
  }
}

TEST(Dynamics, WorkEqualsTheChangeOfKineticEnergy) {
  for (const auto* r : {&AmphiBot(), &Random10()})
    EXPECT_LT(r->work_energy_error, 1e-6) << r->model;
}

TEST(Dynamics, InternalTorquesDoNotMoveTheCentreOfMass) {
  for (const auto* r : {&AmphiBot(), &Random10()}) EXPECT_LT(r->com_drift_m, 1e-10) << r->model;
}

TEST(Dynamics, PlanarChainStaysPlanar) {
  EXPECT_LT(AmphiBot().planarity_error, 1e-12);
}

TEST(Dynamics, AmphiBotIsNeutrallyBuoyantBoxes) {
  const dynamics::Model m = model::AmphiBotChain(model::RobotGeometry{}, 1000.0);
  ASSERT_EQ(m.joints(), 2);
  // 310 mm of 40 x 57 mm modules + an 80 x 4 x 57 mm fin, at 1000 kg/m^3.
  EXPECT_NEAR(dynamics::TotalMass(m), 1000.0 * (0.310 * 0.04 * 0.057 + 0.080 * 0.004 * 0.057),
              1e-12);
  EXPECT_NEAR(m.bodies[0].inertia(5, 5), 1000.0 * 0.130 * 0.04 * 0.057, 1e-12);  // head 0-130 mm
  // The modules follow the joints: joint 1 at 0.20 m makes the head module 0-180 mm, m2 180-220.
  model::RobotGeometry g;
  g.joint1_m = 0.20;
  const dynamics::Model moved = model::AmphiBotChain(g, 1000.0);
  EXPECT_NEAR(moved.bodies[0].inertia(5, 5), 1000.0 * 0.180 * 0.04 * 0.057, 1e-12);
  EXPECT_NEAR(moved.bodies[1].inertia(5, 5), 1000.0 * 0.040 * 0.04 * 0.057, 1e-12);
}

// The PD loop's rate: with kd = 0 the loop oscillates at the square roots of kp M^-1's
// eigenvalues (the rate scales as sqrt(kp)), with kp = 0 it decays at kd M^-1's (linear in kd);
// and a free head makes the joints lighter than with the head held (H_qq): a faster rate.
TEST(Dynamics, JointLoopRateFollowsTheGainsAndTheFreeHead) {
  const dynamics::Model m = model::AmphiBotChain(model::RobotGeometry{}, 1000.0);
  dynamics::State s = dynamics::State::Zero(m);
  s.q << 0.2, -0.1;
  const double w = dynamics::JointLoopRate(m, s, 20.0, 0.0);
  EXPECT_NEAR(dynamics::JointLoopRate(m, s, 80.0, 0.0), 2.0 * w, 1e-9 * w);
  const double d = dynamics::JointLoopRate(m, s, 0.0, 0.5);
  EXPECT_NEAR(dynamics::JointLoopRate(m, s, 0.0, 1.5), 3.0 * d, 1e-9 * d);
  dynamics::Data data(m);
  const Eigen::MatrixXd H = dynamics::MassMatrix(m, s, data);
  const Eigen::MatrixXd Hqq = H.bottomRightCorner(2, 2);
  const double held = 0.5 * Hqq.inverse().eigenvalues().cwiseAbs().maxCoeff();
  EXPECT_GT(d, 1.01 * held);
}

TEST(Dynamics, RotatingFreeBodyKeepsAUnitQuaternion) {
  // A lone, asymmetric free body tumbling for 20 s: the orientation stays a rotation.
  std::mt19937 rng(5);
  dynamics::Model m = RandomChain(0, rng);
  dynamics::State s = RandomState(m, rng, 3.0);
  dynamics::Integrator integ(m, {}, dynamics::Scheme::kRK4);
  for (int k = 0; k < 20000; ++k) integ.Step(k * 1e-3, 1e-3, s);
  EXPECT_NEAR(s.orientation.norm(), 1.0, 1e-15);
  const Mat3 R = s.R();
  EXPECT_ALL_NEAR(R.transpose() * R, Mat3::Identity(), 1e-14);
}

}  // namespace
}  // namespace efish::validation
