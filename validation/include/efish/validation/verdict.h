// A verification check's outcome: the value measured, the bound it must meet, and whether it
// does. The validation reports list them, and `efish validate` exits 2 naming the ones that miss
// (docs/errors.md).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace efish::validation {

struct Verdict {
  std::string check;  ///< what is measured (with the model or case it belongs to)
  double value = 0.0;
  std::string bound;  ///< e.g. "< 1e-10"
  bool pass = false;
};

/// value < bound (a NaN fails).
Verdict Below(const std::string& check, double value, double bound);
/// value > bound (a NaN fails).
Verdict Above(const std::string& check, double value, double bound);

/// The failed checks as "check = value (needs bound)", in order.
std::vector<std::string> Failures(const std::vector<Verdict>& verdicts);

/// {"verdicts": [{check, value, bound, pass}], "pass": all passed}.
nlohmann::json VerdictsJson(const std::vector<Verdict>& verdicts);

/// A Markdown section: "All N checks meet their bounds." or the list of the ones that miss.
std::string VerdictsMarkdown(const std::vector<Verdict>& verdicts);

}  // namespace efish::validation
