#include "efish/config/schema.h"

#include <algorithm>
#include <cctype>
#include <map>

#include "efish/core/io.h"

namespace efish::schema {

std::string EmitYaml(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << node;
  return std::string(out.c_str()) + "\n";
}

std::string EmitFlowYaml(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out.SetMapFormat(YAML::Flow);
  out.SetSeqFormat(YAML::Flow);
  out << node;
  return out.c_str();
}

void CheckUniqueKeys(const YAML::Node& node, const std::string& path, const std::string& source) {
  std::map<std::string, int> first_line;
  for (const auto& kv : node) {
    const int line = kv.first.Mark().line + 1;
    if (!kv.first.IsScalar()) {  // `[0.1, 0.2]: x`, `{a: 1}: x`, `? - a`
      throw InputError(source + ":" + std::to_string(line) + ": " +
                       (path.empty() ? std::string("the top level") : path) +
                       ": a key must be a name, got a " +
                       (kv.first.IsSequence() ? "list"
                        : kv.first.IsMap()    ? "map"
                                              : "null"));
    }
    const std::string key = kv.first.Scalar();
    const auto [it, fresh] = first_line.emplace(key, line);
    if (!fresh)
      throw InputError(source + ":" + std::to_string(line) + ": " +
                       (path.empty() ? key : path + "." + key) + ": duplicate key (first at line " +
                       std::to_string(it->second) + ")");
  }
}

namespace {

// One step of an override's path: a map key, or an index into a list.
struct Step {
  std::string key;
  long index = -1;  ///< >= 0: a list element
};

// "objects[0].center_m" -> objects, [0], center_m. Throws with `fail`.
template <class Fail>
std::vector<Step> ParsePath(const std::string& path, const Fail& fail) {
  std::vector<Step> steps;
  std::size_t i = 0;
  while (true) {
    std::size_t j = i;
    while (j < path.size() && path[j] != '.' && path[j] != '[') ++j;
    if (j == i) fail("empty key in the path");
    steps.push_back({path.substr(i, j - i)});
    while (j < path.size() && path[j] == '[') {
      const std::size_t close = path.find(']', j);
      if (close == std::string::npos) fail("'[' without ']' in the path");
      const std::string digits = path.substr(j + 1, close - j - 1);
      if (digits.empty() || digits.size() > 6 ||
          !std::all_of(digits.begin(), digits.end(),
                       [](unsigned char c) { return std::isdigit(c); }))
        fail("a list index must be a non-negative integer, got [" + digits + "]");
      steps.push_back({"", std::stol(digits)});
      j = close + 1;
    }
    if (j == path.size()) break;
    if (path[j] != '.') fail("expected '.' or '[' after ']' in the path");
    i = j + 1;
  }
  return steps;
}

std::string Prefix(const std::vector<Step>& steps, std::size_t n) {
  std::string p;
  for (std::size_t k = 0; k < n; ++k) {
    if (steps[k].index >= 0) {
      p += "[" + std::to_string(steps[k].index) + "]";
    } else {
      p += (p.empty() ? "" : ".") + steps[k].key;
    }
  }
  return p;
}

}  // namespace

void ApplyOverride(YAML::Node& root, const std::string& assignment) {
  auto fail = [&](const std::string& why) -> void {
    throw InputError("--set " + assignment + ": " + why, InputCause::kBadOverride);
  };
  if (const auto bad = FindNonUtf8(assignment))
    fail("not UTF-8 text (" + bad->what + "; the terminal's encoding is not UTF-8?)");
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) fail("expected key.path=value");
  const std::string path = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  if (text.find_first_not_of(" \t") == std::string::npos)
    fail("the value is empty (to remove a list, give [])");
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail("cannot parse the value: " + e.msg);
  }
  const std::vector<Step> steps = ParsePath(path, fail);
  // Walk down with explicit node copies (yaml-cpp nodes are handles), creating maps as needed;
  // a list index must name an element that exists.
  std::vector<YAML::Node> chain{root};  // keeps every handle of the walk alive
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const Step& s = steps[k];
    const bool last = k + 1 == steps.size();
    YAML::Node node = chain.back();
    if (s.index >= 0) {
      if (!node.IsSequence()) fail("'" + Prefix(steps, k) + "' is not a list");
      if (s.index >= static_cast<long>(node.size()))
        fail("'" + Prefix(steps, k) + "' has " + std::to_string(node.size()) +
             " elements: there is no [" + std::to_string(s.index) + "]");
      if (last) {
        node[static_cast<std::size_t>(s.index)] = value;
        return;
      }
      chain.push_back(node[static_cast<std::size_t>(s.index)]);
      continue;
    }
    if (node.IsDefined() && !node.IsMap() && !node.IsNull())
      fail("'" + Prefix(steps, k) + "' is not a map of keys (it cannot hold '" + s.key + "')");
    if (last) {
      node[s.key] = value;
      return;
    }
    chain.push_back(node[s.key]);
  }
}

}  // namespace efish::schema
