// Error policy (docs/conventions.md): bad user input throws InputError with one message naming
// the source (file, key path, flag) and the rule; broken internal invariants throw InternalError.
// Iterative solvers return summaries instead of throwing.
#pragma once

#include <stdexcept>
#include <string>

namespace efish {

/// What kind of bad input, where a caller acts on it (never by matching the message's text).
enum class InputCause {
  kOther,
  kUnknownKey,   ///< a key that no field of the file's schema has
  kBadOverride,  ///< a --set assignment that cannot be applied (its path, its value's syntax)
};

/// Bad user input: a scenario file, a CLI flag, a data file, an impossible geometry.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what, InputCause cause = InputCause::kOther)
      : std::runtime_error(what), cause_(cause) {}
  InputCause cause() const { return cause_; }

 private:
  InputCause cause_;
};

/// A broken internal invariant (a bug in efish, not in the user's input).
class InternalError : public std::logic_error {
 public:
  explicit InternalError(const std::string& what) : std::logic_error(what) {}
};

/// Throws InternalError with `message` unless `condition` holds.
inline void Require(bool condition, const char* message) {
  if (!condition) throw InternalError(message);
}

}  // namespace efish
