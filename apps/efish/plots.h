// Figures are drawn by Python + matplotlib scripts (apps/efish/plots/) that read only the
// files a command wrote. A missing Python or matplotlib is reported, never fatal.
#pragma once

#include <string>
#include <vector>

namespace efish::cli {

/// Runs `python3 <plots dir>/<script> args...`; prints a warning and returns false on failure.
bool RunPlotScript(const std::string& script, const std::vector<std::string>& args);

}  // namespace efish::cli
