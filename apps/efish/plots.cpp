#include "plots.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace efish::cli {

namespace {
void AppendQuoted(std::string& out, const std::string& s) {
  out.push_back(' ');
  out.push_back('\'');
  for (char c : s) {
    if (c == '\'') {
      out.append("'\\''");
    } else {
      out.push_back(c);
    }
  }
  out.push_back('\'');
}
}  // namespace

bool RunPlotScript(const std::string& script, const std::vector<std::string>& args) {
  // The scripts live in the source tree; EFISH_PLOTS_DIR overrides (e.g. an installed copy).
  const char* env = std::getenv("EFISH_PLOTS_DIR");
  const std::filesystem::path dir = env ? env : EFISH_PLOTS_DIR;
  std::string cmd = "/usr/bin/python3";
  AppendQuoted(cmd, (dir / script).string());
  for (const auto& a : args) AppendQuoted(cmd, a);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "efish: warning: the figure script %s failed (status %d)\n",
                 script.c_str(), rc);
    return false;
  }
  return true;
}

}  // namespace efish::cli
