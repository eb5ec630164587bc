#include "efish/hydro/fluid.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <random>

#include "efish/dynamics/algorithms.h"
#include "efish/model/amphibot.h"
#include "efish/validation/hydro_checks.h"
#include "efish_testing.h"

namespace efish {
namespace {

const validation::HydroReport& Report() {
  static const validation::HydroReport r = [] {
    validation::HydroOptions o;
    o.sweeps = false;
    return validation::CheckHydro(o);
  }();
  return r;
}

TEST(Fluid, AddedInertiaIsSymmetricPositiveSemidefiniteWithTheSliceMasses) {
  const hydro::Fluid fluid(model::AmphiBotHydro(model::RobotGeometry{}), {});
  for (const auto& link : fluid.geometry().links) {
    const dynamics::Mat6 I = fluid.AddedInertia(link);
    EXPECT_ALL_NEAR(I, I.transpose(), 1e-15);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<dynamics::Mat6>(I).eigenvalues().minCoeff(), -1e-12);
    EXPECT_EQ(I(3, 3), 0.0);  // nothing along the tangent
  }
  // Lateral added mass per length for the 57 mm height: C_A rho pi (0.0285)^2, rho pi b^2 =
  // 2.55 kg/m; the modules' rounded 40 x 57 mm section has C_A = 1.263 (test_bem:
  // SectionAddedMass.TheModuleSectionLiesBetweenItsEllipseAndItsSharpRectangle, 0.25 mm
  // elements; AmphiBotHydro's 1 mm elements within 1e-3 of it), the 4 mm fin's about 1.
  EXPECT_NEAR(fluid.LateralAddedMass(0.0285), 2.5518, 1e-4);
  const hydro::Geometry& h = fluid.geometry();
  const double module = h.links.front().slices.front().lateral_coefficient;
  std::printf("section coefficients: modules %.5f, fin %.5f\n", module, h.tail_coefficient);
  EXPECT_NEAR(module, 1.2634, 1e-3);
  EXPECT_GT(h.tail_coefficient, 1.0);
  EXPECT_LT(h.tail_coefficient, 1.1);
  double lateral = 0.0;
  for (const auto& link : fluid.geometry().links) lateral += fluid.AddedInertia(link)(4, 4);
  EXPECT_NEAR(lateral, 2.5518 * (0.310 * module + 0.080 * h.tail_coefficient), 1e-3);
  // With the sections' coefficients off: the ellipse's rho pi b^2 over the whole length.
  hydro::Options off;
  off.section_added_mass = false;
  const hydro::Fluid ellipse(model::AmphiBotHydro(model::RobotGeometry{}), off);
  double plain = 0.0;
  for (const auto& link : ellipse.geometry().links) plain += ellipse.AddedInertia(link)(4, 4);
  EXPECT_NEAR(plain, 2.5518 * 0.390, 1e-3);
}

// The AmphiBot chain (no added mass folded in) and its fluid with the given term switched off.
struct Body {
  model::RobotGeometry g;
  dynamics::Model model = model::AmphiBotChain(g, 1000.0);
  hydro::Fluid fluid;
  dynamics::Data data{model};
  explicit Body(hydro::Options opt) : fluid(model::AmphiBotHydro(g), opt) {}
};
hydro::Options Without(bool tail, bool resistive) {
  hydro::Options opt;
  opt.tail_term = tail;
  opt.resistive = resistive;
  return opt;
}

TEST(Fluid, ResistiveForcesOnlyDissipate) {
  Body b(Without(false, true));
  const dynamics::Model& model = b.model;
  const hydro::Fluid& fluid = b.fluid;
  dynamics::Data& data = b.data;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 50; ++k) {
    dynamics::State s = dynamics::State::Zero(model);
    s.v0 << 0, 0, u(rng), u(rng), u(rng), 0;
    s.q << u(rng), u(rng);
    s.qd << u(rng), u(rng);
    dynamics::Kinematics(model, s, data);
    EXPECT_LE(fluid.Power(data), 0.0);
  }
}

TEST(Fluid, TailTermIsLighthillsAtTheTrailingEdge) {
  Body b(Without(true, false));
  const model::RobotGeometry& g = b.g;
  const dynamics::Model& model = b.model;
  const hydro::Fluid& fluid = b.fluid;
  dynamics::Data& data = b.data;
  dynamics::State s = dynamics::State::Zero(model);
  s.v0 << 0, 0, 0, 0.1, 0.3, 0;  // straight body: u = 0.1, w = 0.3 everywhere
  dynamics::Kinematics(model, s, data);
  dynamics::Wrenches w(3, dynamics::Vec6::Zero());
  fluid.AddWrenches(data, w);
  // m_n of the fin's section at the tail.
  const double m = fluid.LateralAddedMass(0.5 * g.height_m, fluid.geometry().tail_coefficient);
  EXPECT_GT(m, fluid.LateralAddedMass(0.5 * g.height_m));
  EXPECT_NEAR(w[2](3), 0.5 * m * 0.09, 1e-15);                       // + 1/2 m w^2 t (thrust)
  EXPECT_NEAR(w[2](4), -m * 0.1 * 0.3, 1e-15);                       // - m u w n
  EXPECT_NEAR(w[2](2), (g.joint2_m - g.length_m) * w[2](4), 1e-15);  // applied at the tail tip
  EXPECT_EQ(w[0].norm() + w[1].norm(), 0.0);
}

// The verdicts `efish validate hydro` exits on: all pass on the model; a Lighthill error that
// grows as the amplitude shrinks, or a gait that swims faster than its wave, fails by name.
TEST(Hydro, VerdictsPassAndBrokenValuesFailByName) {
  const auto failed = validation::Failures(validation::Verdicts(Report()));
  EXPECT_TRUE(failed.empty()) << failed[0];
  validation::HydroReport broken = Report();
  ASSERT_GE(broken.lighthill.size(), 3u);
  broken.lighthill[2].relative_error = 2 * broken.lighthill[1].relative_error;
  broken.paper_gait.slip = 1.2;
  const auto missed = validation::Failures(validation::Verdicts(broken));
  ASSERT_EQ(missed.size(), 2u);
  EXPECT_NE(missed[0].find("relative error"), std::string::npos) << missed[0];
  EXPECT_NE(missed[0].find("needs < the larger amplitude's"), std::string::npos) << missed[0];
  EXPECT_EQ(missed[1], "paper gait: slip U / c = 1.2 (needs < 1)");
}

TEST(Hydro, ReactiveOnlyConservesBodyPlusAddedKineticEnergy) {
  EXPECT_LT(Report().energy_drift, 1e-8);
}

TEST(Hydro, SteadyTranslationDalembertAndMunk) {
  EXPECT_LT(Report().dalembert_force, 1e-12);
  EXPECT_LT(Report().munk_error, 1e-8);
}

TEST(Hydro, TetheredThrustTendsToLighthill) {
  const auto& l = Report().lighthill;
  ASSERT_GE(l.size(), 3u);
  for (std::size_t i = 1; i < l.size(); ++i) {
    EXPECT_LT(l[i].amplitude_m, l[i - 1].amplitude_m);
    EXPECT_LT(l[i].relative_error, l[i - 1].relative_error) << "error must decrease with H";
    EXPECT_GT(l[i].thrust_N, 0.0);
  }
  EXPECT_LT(l.back().relative_error, 0.05);
}

// Towed at U / c = 0.3, 0.6, 0.9: the model's mean thrust and joint power tend to Lighthill's
// elongated-body formulas on the same tail motion as the amplitude falls (second order), and so
// its Froude efficiency. Dropping the tail term's lateral part -m u w (invisible at U = 0) makes
// the thrust 15-53 % off and the power 100 % (docs/hydro.md).
TEST(Hydro, TowedWaveTendsToLighthillsThrustAndEfficiency) {
  const auto& towed = Report().towed;
  ASSERT_EQ(towed.size(), 9u);
  for (double slip : {0.3, 0.6, 0.9}) {
    std::vector<validation::TowedPoint> at;
    for (const auto& t : towed) {
      if (t.slip == slip) at.push_back(t);
    }
    ASSERT_EQ(at.size(), 3u) << slip;
    for (std::size_t i = 1; i < at.size(); ++i) {
      EXPECT_LT(at[i].amplitude_m, at[i - 1].amplitude_m);
      EXPECT_LT(at[i].thrust_error, 0.35 * at[i - 1].thrust_error) << slip;  // ~1/4 per halving
      EXPECT_LT(at[i].power_error, 0.35 * at[i - 1].power_error) << slip;
    }
    EXPECT_GT(at.back().thrust_N, 0.0) << slip;
    EXPECT_LT(at.back().thrust_error, 2e-3) << slip;
    EXPECT_LT(at.back().power_error, 5e-3) << slip;
    EXPECT_NEAR(at.back().efficiency, at.back().lighthill_efficiency, 3e-3) << slip;
  }
}

// Towed against the closed forms of the prescribed wave (references from h alone, not the model's
// tail): thrust and power errors fall at first order in 1/N as the body and the amplitude are
// refined together, to under 1 % at N = 320. A tail term 10 % too large in its -1/2 m w^2 part, or
// 5 % in its -m u w part, leaves them at 2-6 % with observed orders 0.02-0.2 (docs/hydro.md).
TEST(Hydro, TowedWaveTendsToTheClosedFormsOfItsPrescribedMotion) {
  const auto& c = Report().closed_form;
  ASSERT_EQ(c.size(), 10u);
  for (double slip : {0.3, 0.6}) {
    std::vector<validation::ClosedFormPoint> at;
    for (const auto& p : c)
      if (p.slip == slip) at.push_back(p);
    ASSERT_EQ(at.size(), 5u) << slip;
    // The orders of the last pair (160 -> 320 links; 80 -> 160 gives 0.87-0.90 for the thrust,
    // not yet asymptotic), as the report's verdicts take them.
    const auto &a = at[3], &b = at[4];
    EXPECT_EQ(b.links, 2 * a.links);
    EXPECT_GT(std::log2(a.thrust_error / b.thrust_error), 0.9) << slip;
    EXPECT_GT(std::log2(a.power_error / b.power_error), 0.9) << slip;
    EXPECT_GT(at.back().closed_thrust_N, 0.0);
    EXPECT_LT(at.back().thrust_error, 0.01) << slip;
    EXPECT_LT(at.back().power_error, 0.01) << slip;
  }
}

// 10 s of PD-driven swimming with the whole fluid model (added mass, tail term, drag): the joints'
// work = the change of body + added-mass kinetic energy - the work of the explicit fluid wrenches,
// to the integration's accuracy. With the external wrenches' sign flipped in the forward
// dynamics (a bug no other hydro check sees: they use the inverse dynamics or no explicit
// wrench) the run diverges and the residual is NaN.
TEST(Hydro, PowerBalanceClosesWithTheWholeFluidModel) {
  const auto& b = Report().power_balance;
  ASSERT_EQ(b.size(), 3u);
  for (const auto& p : b) {
    EXPECT_GT(p.joint_work_J, 0.0) << p.dt_s;  // the joints drive
    EXPECT_LT(p.fluid_work_J, 0.0) << p.dt_s;  // the tail term and drag take energy out
    std::printf("dt %.2e: joints %.6f J, fluid %.6f J, dKE %.6f J, residual %.2e\n", p.dt_s,
                p.joint_work_J, p.fluid_work_J, p.kinetic_energy_change_J, p.residual);
  }
  EXPECT_LT(b[0].residual, 1e-3);
  EXPECT_LT(b[1].residual, 0.1 * b[0].residual);
  EXPECT_LT(b[2].residual, 1e-6);
}

// Independent of the Kirchhoff closed forms: the rigid body accelerated from rest needs the
// textbook mass + added mass (rho pi b^2 per length sideways, none forward), and in yaw the
// strip integral rho pi b^2 L^3 / 3, reached at second order in the slice length. Flipping the
// sign of the slices' force-moment coupling in the added inertia breaks the yaw row.
TEST(Hydro, PrescribedAccelerationNeedsTheTextbookAddedMass) {
  std::vector<double> yaw;
  for (int n : {8, 16, 32}) {
    const validation::PrescribedAccelerationErrors e = validation::PrescribedAcceleration(n);
    EXPECT_LT(e.lateral, 1e-12) << n;
    EXPECT_LT(e.axial, 1e-12) << n;
    yaw.push_back(e.yaw);
    std::printf("%d slices per module: yaw moment error %.3e\n", n, e.yaw);
  }
  EXPECT_LT(yaw[0], 1e-3);
  for (std::size_t i = 0; i + 1 < yaw.size(); ++i) EXPECT_GT(std::log2(yaw[i] / yaw[i + 1]), 1.9);
}

// The resistive terms through the whole chain against a drag integrated by hand from the body's
// dimensions (validation::TowedRigid): forward, sideways (force and moment about the nose) and
// Lighthill's tail term, at a slow and a fast tow (the drag is quadratic in the speed).
TEST(Hydro, TowedRigidBodyFeelsTheDragIntegratedByHand) {
  for (double U : {0.05, 0.2, 0.5}) {
    const validation::TowedRigidErrors e = validation::TowedRigid(U);
    EXPECT_LT(e.axial, 1e-12) << U;
    EXPECT_LT(e.lateral, 1e-12) << U;
    EXPECT_LT(e.moment, 1e-12) << U;
    EXPECT_LT(e.tail, 1e-12) << U;
  }
  EXPECT_LT(Report().towed_axial_error, 1e-9);
}

TEST(Hydro, MirroredGaitMirrorsTheTrajectory) {
  EXPECT_LT(Report().mirror_error, 1e-9);
}

TEST(Hydro, PaperGaitSwimsForwardStraightAndSlowerThanTheWave) {
  const auto& p = Report().paper_gait;
  EXPECT_GT(p.speed_m_s, 0.05);
  EXPECT_LT(p.speed_m_s, 0.25);
  EXPECT_LT(p.speed_m_s, p.wave_speed_m_s);
  EXPECT_LT(p.periodic_change, 1e-3);    // periodic steady regime
  EXPECT_LT(p.heading_drift_deg, 0.01);  // straight line
}

}  // namespace
}  // namespace efish
