#include "efish/validation/verdict.h"

#include <cstdio>
#include <sstream>

namespace efish::validation {

namespace {

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

Verdict Below(const std::string& check, double value, double bound) {
  return {check, value, "< " + Number(bound), value < bound};
}

Verdict Above(const std::string& check, double value, double bound) {
  return {check, value, "> " + Number(bound), value > bound};
}

std::vector<std::string> Failures(const std::vector<Verdict>& verdicts) {
  std::vector<std::string> out;
  for (const Verdict& v : verdicts) {
    if (!v.pass) out.push_back(v.check + " = " + Number(v.value) + " (needs " + v.bound + ")");
  }
  return out;
}

nlohmann::json VerdictsJson(const std::vector<Verdict>& verdicts) {
  nlohmann::json list = nlohmann::json::array();
  bool all = true;
  for (const Verdict& v : verdicts) {
    list.push_back({{"check", v.check}, {"value", v.value}, {"bound", v.bound}, {"pass", v.pass}});
    all = all && v.pass;
  }
  return {{"verdicts", list}, {"pass", all}};
}

std::string VerdictsMarkdown(const std::vector<Verdict>& verdicts) {
  std::ostringstream os;
  const std::vector<std::string> failed = Failures(verdicts);
  os << "\n## Verdict\n\n";
  if (failed.empty()) {
    os << "All " << verdicts.size() << " checks meet their bounds.\n";
  } else {
    os << "**" << failed.size() << " of " << verdicts.size() << " checks miss their bounds:**\n\n";
    for (const std::string& f : failed) os << "- " << f << "\n";
  }
  return os.str();
}

}  // namespace efish::validation
