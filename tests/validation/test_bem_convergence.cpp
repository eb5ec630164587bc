// Observed orders of the BEM against analytic solutions (label: convergence).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "efish/validation/bem_convergence.h"
#include "efish/validation/production_mesh.h"

namespace efish::validation {
namespace {

const std::vector<CaseStudy>& Studies() {
  static const std::vector<CaseStudy> studies = RunBemConvergence();
  return studies;
}

// The production mesh (docs/bem.md): at the default element sizes the object-induced relative
// changes dI/I are within a tenth of their Richardson-extrapolated signal. The check can fail:
// four times coarser defaults fail it (ahead of the nose their dI/I is not yet monotone, so there
// is no Richardson estimate to trust), and so does an error of 0.2 times the signal.
TEST(ProductionMesh, DefaultSizesResolveTheObjectSignalsToATenth) {
  const ProductionMeshStudy s = RunProductionMeshStudy(/*quick=*/true);
  ASSERT_EQ(s.poses.size(), 2u);
  EXPECT_LT(s.poses[0].change[2].limit, -0.05);  // the column beside e3 lowers I3
  EXPECT_LT(s.poses[1].change[1].limit, -0.03);  // ahead of the nose, I2
  const std::vector<Verdict> verdicts = Verdicts(s);
  EXPECT_GE(verdicts.size(), 15u);  // e1..e3 carry a signal of 0.5 % or more at both poses
  const std::vector<std::string> failed = Failures(verdicts);
  EXPECT_TRUE(failed.empty()) << failed[0];
  for (const ProductionPose& p : s.poses) {
    for (int e = 0; e < 3; ++e) {
      std::printf("%s e%d: dI/I %.4f %%, error at the defaults %.1e points, order %.2f\n",
                  p.name.c_str(), e + 1, 100 * p.change[e].limit,
                  100 * p.change[e].error_at_default, p.change[e].order);
    }
  }
  ProductionMeshStudy doctored = s;
  Extrapolated& q = doctored.poses[0].change[2];
  q.error_at_default = 0.2 * std::abs(q.limit);
  const std::vector<std::string> missed = Failures(Verdicts(doctored));
  ASSERT_EQ(missed.size(), 1u);
  EXPECT_NE(missed[0].find("beside e3 (5 cm gap), e3: dI/I error at the defaults / |dI/I| = 0.2"),
            std::string::npos)
      << missed[0];
  electric::ElectricMeshing coarse;
  coarse.scene_element_m *= 4;
  coarse.robot_element_m *= 4;
  const std::vector<std::string> coarse_failed =
      Failures(Verdicts(RunProductionMeshStudy(/*quick=*/true, coarse)));
  EXPECT_FALSE(coarse_failed.empty()) << "4x coarser defaults pass";
  for (const std::string& f : coarse_failed) std::printf("coarse: %s\n", f.c_str());
}

TEST(BemConvergence, EveryCaseReachesItsExpectedOrder) {
  ASSERT_GE(Studies().size(), 13u);
  for (const auto& s : Studies()) {
    if (s.exact) {
      EXPECT_EQ(s.element, ElementType::kQuadratic) << s.name << ": only expected for quadratics";
      continue;
    }
    EXPECT_GT(s.order_fitted, s.expected_order - 0.1)
        << s.name << " (" << (s.element == ElementType::kConstant ? "constant" : "quadratic")
        << ") fitted on " << s.order_quantity;
  }
}

double FinestPairOrder(const CaseStudy& s, const std::vector<double>& e) {
  const std::size_t n = e.size();
  return std::log(e[n - 2] / e[n - 1]) / std::log(double(s.n[n - 1]) / s.n[n - 2]);
}

TEST(BemConvergence, ConstantElementsSecondOrderOnEveryQuantityOfTheAnalyticCases) {
  for (const auto& s : Studies()) {
    if (s.element != ElementType::kConstant || s.name == "robot_in_tank_manufactured") continue;
    for (const auto* e : {&s.error_potential, &s.error_flux, &s.error_current}) {
      if (e->size() < 3) continue;
      EXPECT_GT(FinestPairOrder(s, *e), 1.9) << s.name;
    }
  }
}

TEST(BemConvergence, RobotManufacturedSolution) {
  const CaseStudy* robot = nullptr;
  for (const auto& s : Studies()) {
    if (s.name == "robot_in_tank_manufactured") robot = &s;
  }
  ASSERT_NE(robot, nullptr);
  ASSERT_GE(robot->n.size(), 4u);
  // Potential (Neumann part) and electrode currents: second order with algebraic grading.
  EXPECT_GT(robot->order_fitted, 1.9);
  EXPECT_GT(FinestPairOrder(*robot, robot->error_current), 1.9);
  // Pointwise flux on the electrodes (first-kind part) in the max norm: the midpoint
  // superconvergence is lost at the Dirichlet/Neumann junctions, so only O(h) is expected there.
  EXPECT_GT(FinestPairOrder(*robot, robot->error_flux), 0.9);
  EXPECT_LT(robot->error_current.back(), 1e-3);
}

TEST(BemConvergence, QuadraticElementsBeatConstantOnesAtTheFinestLevel) {
  for (std::size_t i = 0; i + 1 < Studies().size(); ++i) {
    const auto& c = Studies()[i];
    const auto& q = Studies()[i + 1];
    if (c.element != ElementType::kConstant || q.element != ElementType::kQuadratic) continue;
    ASSERT_EQ(c.name, q.name);
    const auto& ec = c.error_potential.empty() ? c.error_flux : c.error_potential;
    const auto& eq = q.error_potential.empty() ? q.error_flux : q.error_potential;
    if (ec.empty()) continue;
    EXPECT_LT(eq.back(), ec.back()) << c.name;
  }
}

}  // namespace
}  // namespace efish::validation
