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

std::filesystem::path DataDir(const char* env_name, const std::string& installed,
                              const std::string& source) {
  if (const char* env = std::getenv(env_name)) return env;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto dir = exe.parent_path().parent_path() / "share" / "efish" / installed;
    if (std::filesystem::is_directory(dir, ec)) return dir;
  }
  return source;
}

bool RunPlotScript(const std::string& script, const std::vector<std::string>& args) {
  const std::filesystem::path dir = DataDir("EFISH_PLOTS_DIR", "plots", EFISH_PLOTS_DIR);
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
