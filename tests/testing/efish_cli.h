// Runs the built `efish` tool (path EFISH_BIN from CMake) and captures its status and output.
#pragma once

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace efish::testing {

struct CliResult {
  int status;          ///< exit status (-1 if killed by a signal)
  std::string output;  ///< stdout and stderr, interleaved
};

inline CliResult RunEfish(const std::string& args) {
  const std::string cmd = std::string(EFISH_BIN) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int raw = pclose(p);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, out};
}

/// Writes `text` to a file in the temporary folder and returns its path.
inline std::filesystem::path WriteTempFile(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

inline int CountLines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

}  // namespace efish::testing
