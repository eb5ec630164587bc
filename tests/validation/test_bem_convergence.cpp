// Observed orders of the BEM against analytic solutions (label: convergence).
#include <gtest/gtest.h>

#include <cmath>

#include "efish/validation/bem_convergence.h"

namespace efish::validation {
namespace {

const std::vector<CaseStudy>& Studies() {
  static const std::vector<CaseStudy> studies = RunBemConvergence();
  return studies;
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
