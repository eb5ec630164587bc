#include "efish/config/schema.h"

namespace efish::schema {

std::string EmitYaml(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << node;
  return std::string(out.c_str()) + "\n";
}

void ApplyOverride(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--set " + assignment + ": expected key.path=value");
  }
  const std::string path = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw InputError("--set " + assignment + ": cannot parse the value: " + e.msg);
  }
  std::vector<std::string> keys;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    keys.push_back(path.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  // Walk down with explicit node copies (yaml-cpp nodes are handles), creating maps as needed.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    if (keys[i].empty()) throw InputError("--set " + assignment + ": empty key in the path");
    YAML::Node parent = chain.back();
    if (parent.IsDefined() && !parent.IsMap() && !parent.IsNull()) {
      throw InputError("--set " + assignment + ": '" + keys[i] + "' is inside a non-map value");
    }
    chain.push_back(parent[keys[i]]);
  }
  if (keys.back().empty()) throw InputError("--set " + assignment + ": empty key in the path");
  chain.back()[keys.back()] = value;
}

}  // namespace efish::schema
