// Figures are drawn by Python + matplotlib scripts (apps/efish/plots/) that read only the
// files a command wrote. A missing Python or matplotlib is reported, never fatal.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace efish::cli {

/// A folder of data the tool ships: $ENV_NAME if set, else <prefix>/share/efish/<installed> beside
/// an installed tool, else the source tree's `source`.
std::filesystem::path DataDir(const char* env_name, const std::string& installed,
                              const std::string& source);

/// Runs `python3 <plots dir>/<script> args...`; prints a warning and returns false on failure.
bool RunPlotScript(const std::string& script, const std::vector<std::string>& args);

}  // namespace efish::cli
