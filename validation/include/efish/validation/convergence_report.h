// The convergence reports of `efish convergence bem|bem3d` as one call (the tool and the Python
// module both use it): the study, its JSON and Markdown, how many cases missed their order, and
// (2-D) the production mesh's error checks.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "efish/validation/bem_convergence.h"
#include "efish/validation/verdict.h"

namespace efish::validation {

struct ConvergenceReport {
  std::string stem;  ///< bem_convergence | bem3d_convergence (the files' names)
  std::vector<CaseStudy> cases;
  nlohmann::json json;
  std::string markdown;
  int failed = 0;  ///< cases below their expected order
  /// bem: the production mesh's checks (docs/bem.md); a miss fails the report as a case does.
  std::vector<Verdict> verdicts;
};

/// `what`: "bem" (2-D) or "bem3d" (3-D); `quick`: fewer refinement levels (a smoke run).
/// Throws InputError for another `what`.
ConvergenceReport RunConvergenceReport(const std::string& what, bool quick);

}  // namespace efish::validation
