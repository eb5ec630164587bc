// BEM convergence study against analytic solutions (docs/physics.md section 2): each case is solved
// at a sequence of refinements with constant elements and with quadratic elements on exact
// circles; errors and observed orders go into a JSON + markdown report.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace efish::validation {

enum class ElementType { kConstant, kQuadratic };

struct CaseStudy {
  std::string name;
  std::string description;
  ElementType element;
  std::vector<int> n;  ///< elements on the main circle at each level
  std::vector<double>
      error_potential;                ///< max |phi - exact| / scale where phi is unknown (or empty)
  std::vector<double> error_flux;     ///< max |q - exact| / scale where q is unknown (or empty)
  std::vector<double> error_current;  ///< |I - exact| / |exact| of the case's current (or empty)
  std::string order_quantity;         ///< which error order_fitted is fitted on
  double order_fitted = 0.0;          ///< least-squares order over the finest 3 levels
  std::vector<double> orders_pairwise;
  double expected_order = 2.0;
  bool exact = false;  ///< every error below 1e-8: exact to round-off, no order

  bool Passed() const { return exact || order_fitted > expected_order - 0.1; }
};

struct BemConvergenceOptions {
  std::vector<int> levels_constant = {16, 32, 64, 128, 256};
  std::vector<int> levels_quadratic = {8, 16, 32, 64, 128};
  std::vector<int> levels_robot = {16, 32, 64, 128, 256};
  bool include_robot = true;  ///< the manufactured solution on the AmphiBot-in-tank geometry
};

std::vector<CaseStudy> RunBemConvergence(const BemConvergenceOptions& options = {});

nlohmann::json ToJson(const std::vector<CaseStudy>& cases);
/// `title` and `levels` (what `n` counts) head the report.
std::string ToMarkdown(
    const std::vector<CaseStudy>& cases, const std::string& title = "BEM convergence report",
    const std::string& levels = "`n` = elements on the main circle (the tank has twice as many)",
    const std::string& note = "");

/// Fills the order fields of a study from its errors at mesh sizes h: the order is fitted by
/// least squares over the three finest levels on the quantity with the largest error; a study
/// whose errors all stay below 1e-8 is exact to round-off. `eligible`: the quantities the fit
/// may use (potential, flux, current; empty: all).
void FinishStudy(CaseStudy& study, const std::vector<double>& h,
                 const std::vector<std::string>& eligible = {});

}  // namespace efish::validation
