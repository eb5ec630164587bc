// The convergence reports of `efish convergence bem|bem3d` as one call (the tool and the Python
// module both use it): the study, its JSON and Markdown, and how many cases missed their order.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "efish/validation/bem_convergence.h"

namespace efish::validation {

struct ConvergenceReport {
  std::string stem;  ///< bem_convergence | bem3d_convergence (the files' names)
  std::vector<CaseStudy> cases;
  nlohmann::json json;
  std::string markdown;
  int failed = 0;  ///< cases below their expected order
};

/// `what`: "bem" (2-D) or "bem3d" (3-D); `quick`: fewer refinement levels (a smoke run).
/// Throws InputError for another `what`.
ConvergenceReport RunConvergenceReport(const std::string& what, bool quick);

}  // namespace efish::validation
