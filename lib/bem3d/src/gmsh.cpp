#include "efish/bem3d/gmsh.h"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "efish/core/error.h"
#include "efish/core/io.h"

namespace efish::bem3d {

namespace {

// Whitespace-separated tokens with their line numbers.
class Tokens {
 public:
  Tokens(const std::string& text, std::string source) : source_(std::move(source)) {
    std::istringstream in(text);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      std::istringstream ls(line);
      std::string t;
      // A quoted name ("a b") is one token.
      while (ls >> t) {
        if (t.front() == '"' && (t.size() == 1 || t.back() != '"')) {
          std::string rest;
          std::getline(ls, rest, '"');
          t += " " + rest + "\"";
        }
        tokens_.push_back({t, n});
      }
    }
  }
  bool done() const { return at_ >= tokens_.size(); }
  int line() const {
    return done() ? (tokens_.empty() ? 0 : tokens_.back().line) : tokens_[at_].line;
  }
  std::string Next(const char* what) {
    if (done()) Fail("the file ends where " + std::string(what) + " was expected");
    return tokens_[at_++].text;
  }
  long long Integer(const char* what) {
    const std::string t = Next(what);
    std::size_t used = 0;
    long long v = 0;
    try {
      v = std::stoll(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size())
      Fail("expected " + std::string(what) + " (an integer), got '" + t + "'", -1);
    return v;
  }
  // A count of items each of at least `tokens_per_item` tokens: not negative, and not more than
  // the tokens left in the file (a wrong count must not allocate what the file cannot hold).
  long long Count(const char* what, long long tokens_per_item = 1) {
    const long long v = Integer(what);
    const long long left = static_cast<long long>(tokens_.size() - at_);
    if (v < 0 || v > left / std::max(1LL, tokens_per_item))
      Fail(std::string(what) + " is " + std::to_string(v) + ": expected 0 to the " +
               std::to_string(left / std::max(1LL, tokens_per_item)) +
               " the rest of the file holds",
           -1);
    return v;
  }
  double Number(const char* what) {
    const std::string t = Next(what);
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size() || !std::isfinite(v))
      Fail("expected " + std::string(what) + " (a number), got '" + t + "'", -1);
    return v;
  }
  void Expect(const std::string& word) {
    const std::string t = Next(word.c_str());
    if (t != word) Fail("expected " + word + ", got '" + t + "'", -1);
  }
  // Skips to the token after `word` (an unknown section's end).
  void SkipPast(const std::string& word) {
    while (!done() && tokens_[at_].text != word) ++at_;
    Expect(word);
  }
  [[noreturn]] void Fail(const std::string& what, int back = 0) const {
    const std::size_t k = std::min(tokens_.size() - 1, at_ + back);
    const int ln = tokens_.empty() ? 0 : tokens_[k].line;
    throw InputError(source_ + ":" + std::to_string(ln) + ": " + what);
  }

 private:
  struct Token {
    std::string text;
    int line;
  };
  std::vector<Token> tokens_;
  std::size_t at_ = 0;
  std::string source_;
};

}  // namespace

Mesh ParseGmsh(const std::string& text, const std::string& source,
               const std::map<std::string, GroupSpec>& groups) {
  Tokens tk(text, source);
  std::map<int, std::string> names;                  // physical tag (dim 2) -> name
  std::map<int, std::vector<int>> surface_physical;  // surface entity -> physical tags
  std::map<long long, int> node_index;
  std::vector<Vec3> nodes;
  std::map<int, std::vector<std::array<long long, 3>>> by_group;  // physical tag -> triangles
  bool format = false, elements = false;
  while (!tk.done()) {
    const std::string section = tk.Next("a section");
    if (section == "$MeshFormat") {
      const std::string version = tk.Next("the format version");
      if (version != "4.1") tk.Fail("MSH version " + version + " is not read (only 4.1 ASCII)", -1);
      if (tk.Integer("the file type") != 0)
        tk.Fail("a binary MSH file is not read (only ASCII)", -1);
      tk.Integer("the data size");
      tk.Expect("$EndMeshFormat");
      format = true;
    } else if (section == "$PhysicalNames") {
      const long long n = tk.Integer("the number of physical names");
      for (long long i = 0; i < n; ++i) {
        const long long dim = tk.Integer("a physical group's dimension");
        const long long tag = tk.Integer("a physical tag");
        std::string name = tk.Next("a physical name");
        if (name.size() >= 2 && name.front() == '"' && name.back() == '"')
          name = name.substr(1, name.size() - 2);
        if (dim == 2) names[static_cast<int>(tag)] = name;
      }
      tk.Expect("$EndPhysicalNames");
    } else if (section == "$Entities") {
      long long count[4];
      for (auto& c : count) c = tk.Count("an entity count", 4);
      for (int dim = 0; dim < 4; ++dim) {
        for (long long e = 0; e < count[dim]; ++e) {
          const long long tag = tk.Integer("an entity tag");
          for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) tk.Number("a coordinate");
          const long long np = tk.Count("the number of physical tags");
          std::vector<int> phys;
          for (long long k = 0; k < np; ++k)
            phys.push_back(static_cast<int>(tk.Integer("a physical tag")));
          if (dim == 2) surface_physical[static_cast<int>(tag)] = phys;
          if (dim > 0) {
            const long long nb = tk.Count("the number of bounding entities");
            for (long long k = 0; k < nb; ++k) tk.Integer("a bounding entity");
          }
        }
      }
      tk.Expect("$EndEntities");
    } else if (section == "$Nodes") {
      const long long blocks = tk.Count("the number of node blocks", 4);
      tk.Integer("the number of nodes");
      tk.Integer("the smallest node tag");
      tk.Integer("the largest node tag");
      for (long long b = 0; b < blocks; ++b) {
        tk.Integer("an entity dimension");
        tk.Integer("an entity tag");
        const long long parametric = tk.Integer("the parametric flag");
        const long long n = tk.Count("the number of nodes in the block", 4);
        std::vector<long long> tags(n);
        for (auto& t : tags) t = tk.Integer("a node tag");
        for (long long t : tags) {
          Vec3 p;
          for (int k = 0; k < 3; ++k) p[k] = tk.Number("a node coordinate");
          if (parametric) tk.Fail("parametric nodes are not read");
          if (!node_index.emplace(t, static_cast<int>(nodes.size())).second)
            tk.Fail("node " + std::to_string(t) + " is defined twice", -1);
          nodes.push_back(p);
        }
      }
      tk.Expect("$EndNodes");
    } else if (section == "$Elements") {
      const long long blocks = tk.Count("the number of element blocks", 4);
      tk.Integer("the number of elements");
      tk.Integer("the smallest element tag");
      tk.Integer("the largest element tag");
      for (long long b = 0; b < blocks; ++b) {
        const long long dim = tk.Integer("an entity dimension");
        const long long entity = tk.Integer("an entity tag");
        const long long type = tk.Integer("an element type");
        const long long n = tk.Count("the number of elements in the block", 2);
        // Nodes per element of the common types; only 3-node triangles (type 2) on surfaces are
        // kept, points and lines are skipped, anything else on a surface is refused.
        static const std::map<long long, int> per = {{15, 1}, {1, 2}, {2, 3}, {3, 4},
                                                     {4, 4},  {9, 6}, {8, 3}};
        const auto it = per.find(type);
        if (it == per.end() || (dim == 2 && type != 2))
          tk.Fail("element type " + std::to_string(type) +
                      " is not read (surfaces: 3-node triangles, type 2)",
                  -1);
        std::vector<int> phys;
        if (dim == 2) {
          const auto sp = surface_physical.find(static_cast<int>(entity));
          if (sp == surface_physical.end() || sp->second.empty())
            tk.Fail("surface entity " + std::to_string(entity) +
                        " belongs to no physical group (every surface must be tagged)",
                    -1);
          phys = sp->second;
        }
        for (long long e = 0; e < n; ++e) {
          tk.Integer("an element tag");
          std::array<long long, 3> tri{};
          for (int k = 0; k < it->second; ++k) {
            const long long node = tk.Integer("an element's node");
            if (dim == 2) tri[k] = node;
          }
          if (dim == 2)
            for (int p : phys) by_group[p].push_back(tri);
        }
      }
      tk.Expect("$EndElements");
      elements = true;
    } else if (!section.empty() && section[0] == '$') {
      tk.SkipPast("$End" + section.substr(1));
    } else {
      tk.Fail("expected a section ($MeshFormat, $Nodes, ...), got '" + section + "'", -1);
    }
  }
  if (!format) throw InputError(source + ": no $MeshFormat section (not a MSH file?)");
  if (!elements) throw InputError(source + ": no $Elements section");
  for (const auto& [tag, tris] : by_group) {
    if (!names.count(tag)) names[tag] = std::to_string(tag);  // unnamed groups go by their tag
  }
  // Every group asked for must be in the file (a misspelt name is named with the file's own).
  std::set<std::string> in_file;
  for (const auto& [tag, tris] : by_group) in_file.insert(names[tag]);
  for (const auto& [name, s] : groups) {
    if (in_file.count(name)) continue;
    std::string listed;
    for (const std::string& n : in_file) listed += (listed.empty() ? "'" : ", '") + n + "'";
    throw InputError(source + ": no physical surface group named '" + name +
                     "' in the file (its surface groups: " + (listed.empty() ? "none" : listed) +
                     ")");
  }
  Mesh mesh;
  mesh.vertices = nodes;
  for (const auto& [tag, tris] : by_group) {
    const std::string& name = names[tag];
    const auto spec = groups.find(name);
    if (spec == groups.end()) {
      std::string known;
      for (const auto& [n, s] : groups) known += (known.empty() ? "" : ", ") + n;
      throw InputError(source + ": physical group '" + name +
                       "' has no boundary given for it (given: " + known + ")");
    }
    const int index = static_cast<int>(mesh.boundaries.size());
    Boundary b{
        name, spec->second.kind, spec->second.conductivity_ratio, spec->second.outer, mesh.size(),
        0};
    for (const auto& t : tris) {
      Triangle tri;
      for (int k = 0; k < 3; ++k) {
        const auto it = node_index.find(t[k]);
        if (it == node_index.end())
          throw InputError(source + ": physical group '" + name + "': a triangle uses node " +
                           std::to_string(t[k]) + ", which $Nodes does not define");
        tri.v[k] = it->second;
      }
      tri.boundary = index;
      tri.bc = spec->second.bc;
      mesh.triangles.push_back(tri);
    }
    b.count = mesh.size() - b.first;
    mesh.boundaries.push_back(b);
  }
  // Turn round a closed surface that faces away from the water (CAD surfaces come either way);
  // ValidateMesh then checks closure and a consistent orientation.
  for (Boundary& b : mesh.boundaries) {
    double volume = 0.0;
    for (int t = b.first; t < b.first + b.count; ++t) {
      const auto& v = mesh.triangles[t].v;
      volume += mesh.vertices[v[0]].dot(mesh.vertices[v[1]].cross(mesh.vertices[v[2]])) / 6.0;
    }
    if ((volume > 0) != b.outer)
      for (int t = b.first; t < b.first + b.count; ++t)
        std::swap(mesh.triangles[t].v[1], mesh.triangles[t].v[2]);
  }
  try {
    ValidateMesh(mesh);
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
  return mesh;
}

Mesh ReadGmsh(const std::filesystem::path& path, const std::map<std::string, GroupSpec>& groups) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path.string() + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string() + ": not a regular file (a folder or a device)");
  return ParseGmsh(ReadTextFile(path), path.string(), groups);
}

}  // namespace efish::bem3d
