#include "plots.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace efish::cli {

namespace {
std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

bool RunPlotScript(const std::string& script, const std::vector<std::string>& args) {
  // The scripts live in the source tree; EFISH_PLOTS_DIR overrides (e.g. an installed copy).
  const char* env = std::getenv("EFISH_PLOTS_DIR");
  const std::filesystem::path dir = env ? env : EFISH_PLOTS_DIR;
  std::string cmd = "/usr/bin/python3 " + Quote((dir / script).string());
  for (const auto& a : args) cmd += " " + Quote(a);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "efish: warning: the figure script %s failed (status %d)\n",
                 script.c_str(), rc);
    return false;
  }
  return true;
}

}  // namespace efish::cli
