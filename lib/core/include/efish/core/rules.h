// Rules on the fields of an options struct, and name tables of its enumerations. A module's
// options struct describes its own keys once, in
//   template <class V> void Visit(V& v) { v("key", field, schema::Positive()); ... }
// and a visitor reads, validates or writes them (efish/config/schema.h for YAML). This header
// knows no file format, so the physics modules can own their schema without depending on one.
#pragma once

#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace efish::schema {

/// A numeric rule on a field; Describe() completes "expected ...".
struct Rule {
  enum class Kind { kAny, kPositive, kNonNegative, kRange, kOpenRange };
  Kind kind = Kind::kAny;
  double lo = 0.0, hi = 0.0;
  bool required = false;

  bool Check(double x) const {
    switch (kind) {
      case Kind::kAny:
        return true;
      case Kind::kPositive:
        return x > 0.0;
      case Kind::kNonNegative:
        return x >= 0.0;
      case Kind::kRange:
        return x >= lo && x <= hi;
      case Kind::kOpenRange:
        return x > lo && x < hi;
    }
    return false;
  }
  std::string Describe() const {
    std::ostringstream os;
    switch (kind) {
      case Kind::kAny:
        os << "a finite number";
        break;
      case Kind::kPositive:
        os << "a positive number";
        break;
      case Kind::kNonNegative:
        os << "a number >= 0";
        break;
      case Kind::kRange:
        os << "a number in [" << lo << ", " << hi << "]";
        break;
      case Kind::kOpenRange:
        os << "a number in (" << lo << ", " << hi << ")";
        break;
    }
    return os.str();
  }
  /// The same rule, for a field that must be present.
  Rule Required() const {
    Rule r = *this;
    r.required = true;
    return r;
  }
};
inline Rule Any() {
  return {};
}
inline Rule Positive() {
  return {Rule::Kind::kPositive};
}
inline Rule NonNegative() {
  return {Rule::Kind::kNonNegative};
}
inline Rule Range(double lo, double hi) {
  return {Rule::Kind::kRange, lo, hi};
}
/// lo < x < hi.
inline Rule OpenRange(double lo, double hi) {
  return {Rule::Kind::kOpenRange, lo, hi};
}

/// Name <-> value table of an enumeration.
template <class E>
using EnumTable = std::vector<std::pair<const char*, E>>;

}  // namespace efish::schema
