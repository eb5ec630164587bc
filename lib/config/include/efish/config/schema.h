// Declarative YAML schemas for options structs (the rules themselves: efish/core/rules.h). A
// struct lists its fields once, in
//   template <class V> void Visit(V& v) { v("key", field, rule); v.Enum("kind", kind, table); }
// and the same list serves reading (with validation: unknown keys, wrong types, out-of-range
// values and missing required fields are one InputError naming the file, the key path and the
// rule) and writing (the resolved file with every default visible).
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "efish/core/error.h"
#include "efish/core/rules.h"
#include "efish/core/types.h"

namespace efish::schema {

/// A position given as [x, y] or, where the third dimension counts, [x, y, z] [m].
struct Point {
  Vec2 xy = Vec2::Zero();
  std::optional<double> z;  ///< absent for a 2-element list
  bool operator==(const Point&) const = default;
};

/// The node's value as a finite number; nothing for a non-scalar, a quoted scalar (a string:
/// "1" is not 1), a non-number, NaN or inf.
inline std::optional<double> FiniteNumber(const YAML::Node& n) {
  if (!n.IsScalar() || n.Tag() == "!") return std::nullopt;
  try {
    const double x = n.as<double>();
    if (std::isfinite(x)) return x;
  } catch (const YAML::Exception&) {
  }
  return std::nullopt;
}

/// Throws InputError ("source:line: path.key: duplicate key (first at line N)") when the map
/// `node` has a key twice; YAML parsers would otherwise keep one of them silently.
void CheckUniqueKeys(const YAML::Node& node, const std::string& path, const std::string& source);

template <class T, class V>
concept Visitable = requires(T& t, V& v) {
  t.Visit(v);
};

/// Reads a YAML map into a struct, validating as it goes.
class Reader {
 public:
  Reader(YAML::Node node, std::string path, std::string source)
      : node_(std::move(node)), path_(std::move(path)), source_(std::move(source)) {
    if (node_ && !node_.IsMap() && !node_.IsNull()) Fail(path_, "expected a map of keys", node_);
    if (node_ && node_.IsMap()) CheckUniqueKeys(node_, path_, source_);
  }

  /// The `--set` assignments applied to the document: an error at a key they set names the
  /// assignment instead of a line of the file.
  void SetOverrides(std::vector<std::string> overrides) {
    overrides_ = std::make_shared<const std::vector<std::string>>(std::move(overrides));
  }

  template <class T>
  void operator()(const char* key, T& value, Rule rule = Any()) {
    consumed_.insert(key);
    const YAML::Node n = node_ ? node_[key] : YAML::Node();
    const std::string path = Child(key);
    if (!n || n.IsNull()) {
      if (rule.required) Fail(path, "is required but missing", n);
      return;
    }
    Parse(n, path, value, rule);
  }

  template <class E>
  void Enum(const char* key, E& value, const EnumTable<E>& table) {
    consumed_.insert(key);
    const YAML::Node n = node_ ? node_[key] : YAML::Node();
    if (!n || n.IsNull()) return;
    const std::string path = Child(key);
    std::string names;
    if (n.IsScalar()) {
      for (const auto& [name, v] : table) {
        if (n.Scalar() == name) {
          value = v;
          return;
        }
      }
    }
    for (const auto& [name, v] : table) names += std::string(names.empty() ? "" : ", ") + name;
    Fail(path, "expected one of {" + names + "}, got " + Show(n), n);
  }

  /// Rejects keys that no field consumed.
  void Finish() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!consumed_.count(k)) {
        std::string known;
        for (const auto& c : consumed_) known += (known.empty() ? "" : ", ") + c;
        Fail(Child(k.c_str()), "unknown key (known keys here: " + known + ")", kv.first,
             InputCause::kUnknownKey);
      }
    }
  }

  /// Throws the one-line InputError for `path`.
  [[noreturn]] void Fail(const std::string& path, const std::string& what, const YAML::Node& at,
                         InputCause cause = InputCause::kOther) const {
    std::string where = source_;
    if (const std::string* set = OverrideOf(path)) {
      where += ": --set " + *set;
    } else if (at && at.Mark().line >= 0) {
      where += ":" + std::to_string(at.Mark().line + 1);
    }
    throw InputError(
        where + ": " + (path.empty() ? std::string("(top level)") : path) + ": " + what, cause);
  }

 private:
  std::string Child(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

  // The last assignment that set `path` or a map or list holding it.
  const std::string* OverrideOf(const std::string& path) const {
    if (!overrides_) return nullptr;
    for (auto it = overrides_->rbegin(); it != overrides_->rend(); ++it) {
      const std::string key = it->substr(0, it->find('='));
      if (path == key || (path.size() > key.size() && path.compare(0, key.size(), key) == 0 &&
                          (path[key.size()] == '.' || path[key.size()] == '[')))
        return &*it;
    }
    return nullptr;
  }

  static std::string Show(const YAML::Node& n) {
    if (n.IsScalar() && n.Tag() == "!") return "the quoted string '" + n.Scalar() + "'";
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a map";
    return "nothing";
  }

  double Number(const YAML::Node& n, const std::string& path, const Rule& rule) const {
    const std::optional<double> x = FiniteNumber(n);
    if (!x) Fail(path, "expected " + rule.Describe() + ", got " + Show(n), n);
    if (!rule.Check(*x)) Fail(path, "expected " + rule.Describe() + ", got " + n.Scalar(), n);
    return *x;
  }

  void Parse(const YAML::Node& n, const std::string& path, double& v, const Rule& rule) const {
    v = Number(n, path, rule);
  }
  void Parse(const YAML::Node& n, const std::string& path, int& v, const Rule& rule) const {
    const double x = Number(n, path, rule);
    if (x != std::floor(x) || std::abs(x) > 1e9)
      Fail(path, "expected an integer, got " + Show(n), n);
    v = static_cast<int>(x);
  }
  void Parse(const YAML::Node& n, const std::string& path, std::int64_t& v,
             const Rule& rule) const {
    const double x = Number(n, path, rule);
    if (x != std::floor(x) || std::abs(x) > 9007199254740992.0)  // 2^53: exact in a double
      Fail(path, "expected an integer, got " + Show(n), n);
    v = static_cast<std::int64_t>(x);
  }
  void Parse(const YAML::Node& n, const std::string& path, bool& v, const Rule&) const {
    if (!n.IsScalar()) Fail(path, "expected true or false, got " + Show(n), n);
    try {
      v = n.as<bool>();
    } catch (const YAML::Exception&) {
      Fail(path, "expected true or false, got " + Show(n), n);
    }
  }
  void Parse(const YAML::Node& n, const std::string& path, std::string& v, const Rule&) const {
    if (!n.IsScalar()) Fail(path, "expected a string, got " + Show(n), n);
    v = n.Scalar();
  }
  // A map or a list that the caller reads itself (the sweep plan's maps from scenario keys).
  void Parse(const YAML::Node& n, const std::string&, YAML::Node& v, const Rule&) const { v = n; }
  void Parse(const YAML::Node& n, const std::string& path, Vec2& v, const Rule& rule) const {
    if (!n.IsSequence() || n.size() != 2) Fail(path, "expected a pair [x, y], got " + Show(n), n);
    for (int i = 0; i < 2; ++i) v[i] = Number(n[i], path + "[" + std::to_string(i) + "]", rule);
  }
  void Parse(const YAML::Node& n, const std::string& path, Point& v, const Rule& rule) const {
    if (!n.IsSequence() || (n.size() != 2 && n.size() != 3))
      Fail(path, "expected [x, y] or [x, y, z], got " + Show(n), n);
    for (int i = 0; i < 2; ++i) v.xy[i] = Number(n[i], path + "[" + std::to_string(i) + "]", rule);
    v.z.reset();
    if (n.size() == 3) v.z = Number(n[2], path + "[2]", rule);
  }
  template <class T>
  void Parse(const YAML::Node& n, const std::string& path, std::vector<T>& v,
             const Rule& rule) const {
    if (!n.IsSequence()) Fail(path, "expected a list, got " + Show(n), n);
    v.assign(n.size(), T{});
    for (std::size_t i = 0; i < n.size(); ++i) {
      Parse(n[i], path + "[" + std::to_string(i) + "]", v[i], rule);
    }
  }
  template <class T>
  void Parse(const YAML::Node& n, const std::string& path, std::optional<T>& v,
             const Rule& rule) const {
    v.emplace();
    Parse(n, path, *v, rule);
  }
  template <Visitable<Reader> T>
  void Parse(const YAML::Node& n, const std::string& path, T& v, const Rule&) const {
    Reader sub(n, path, source_);
    sub.overrides_ = overrides_;
    v.Visit(sub);
    sub.Finish();
  }

  YAML::Node node_;
  std::string path_, source_;
  std::set<std::string> consumed_;
  std::shared_ptr<const std::vector<std::string>> overrides_;
};

/// Writes a struct as a YAML map (every field, defaults included).
class Writer {
 public:
  explicit Writer(YAML::Node& out) : out_(out) {}

  template <class T>
  void operator()(const char* key, const T& value, Rule = Any()) {
    Emit(key, value);
  }
  template <class E>
  void Enum(const char* key, const E& value, const EnumTable<E>& table) {
    for (const auto& [name, v] : table) {
      if (v == value) out_[key] = std::string(name);
    }
  }

  template <class T>
  static YAML::Node ToNode(const T& v) {
    YAML::Node n;
    if constexpr (Visitable<T, Writer>) {
      Writer w(n);
      const_cast<T&>(v).Visit(w);  // Visit does not modify through a Writer
    } else if constexpr (std::is_same_v<T, Vec2>) {
      n.push_back(v.x());
      n.push_back(v.y());
      n.SetStyle(YAML::EmitterStyle::Flow);
    } else if constexpr (std::is_same_v<T, Point>) {
      n.push_back(v.xy.x());
      n.push_back(v.xy.y());
      if (v.z) n.push_back(*v.z);
      n.SetStyle(YAML::EmitterStyle::Flow);
    } else {
      n = v;
    }
    return n;
  }

 private:
  template <class T>
  void Emit(const char* key, const T& v) {
    out_[key] = ToNode(v);
  }
  template <class T>
  void Emit(const char* key, const std::vector<T>& v) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (const auto& x : v) seq.push_back(ToNode(x));
    if constexpr (std::is_arithmetic_v<T>) seq.SetStyle(YAML::EmitterStyle::Flow);
    out_[key] = seq;
  }
  template <class T>
  void Emit(const char* key, const std::optional<T>& v) {
    if (v) Emit(key, *v);
  }

  YAML::Node& out_;
};

/// Emits a node as YAML text with full double precision.
std::string EmitYaml(const YAML::Node& node);
/// The same on one line, every map and sequence in flow style (`{a: 1, b: [2, 3]}`): the value
/// of a `key=value` override. No final newline.
std::string EmitFlowYaml(const YAML::Node& node);

/// Applies `key.path=value` overrides (from `--set`) to a parsed document; the value is parsed
/// as YAML (so `[1, 2]` and `true` work). Throws InputError on a malformed override.
void ApplyOverride(YAML::Node& root, const std::string& assignment);

}  // namespace efish::schema
