// SIGINT / SIGTERM caught while a long command runs, so that it can stop at the next step and
// write what it has computed (docs/simulator.md, outputs). The handler only records the signal;
// the work polls `Caught()`.
#pragma once

#include <csignal>
#include <stdexcept>
#include <string>

namespace efish {

/// An interrupted command, after it wrote its outputs: the CLI prints the message and exits with
/// 128 + the signal.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& what) : std::runtime_error(what), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// Installs the handlers while it lives; the previous ones come back when it goes.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// The signal caught since construction (SIGINT or SIGTERM), 0 for none.
  static int Caught();
  /// "SIGINT", "SIGTERM".
  static const char* Name(int signal);

 private:
  struct sigaction previous_int_ {
  }, previous_term_{};
};

}  // namespace efish
