// A progress line for long runs on stderr: redrawn in place on a terminal; otherwise (a log
// file, a pipe) a plain line every 10 s.
#pragma once

#include <chrono>
#include <string>

namespace efish {

class Progress {
 public:
  /// `label` prefixes the line; `total` is the amount of work (e.g. simulated seconds).
  Progress(std::string label, double total, bool enabled = true);
  ~Progress();

  /// Reports `done` (same unit as total); redraws at most ~10 times per second.
  void Update(double done);
  /// Ends the line (called by the destructor too).
  void Finish();

  static bool StderrIsTerminal();

 private:
  std::string label_;
  double total_;
  bool enabled_, terminal_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace efish
