#include "efish/core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace efish {

Progress::Progress(std::string label, double total, bool enabled)
    : label_(std::move(label)), total_(total), enabled_(enabled), terminal_(StderrIsTerminal()) {
  start_ = last_ = std::chrono::steady_clock::now();
}

Progress::~Progress() {
  Finish();
}

bool Progress::StderrIsTerminal() {
  return ::isatty(STDERR_FILENO) == 1;
}

void Progress::Update(double done) {
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (terminal_) {
    if (now - last_ < std::chrono::milliseconds(100) && done < total_) return;
  } else if (now - last_ < std::chrono::seconds(10)) {
    return;  // not a terminal: a line every 10 s, none for short work
  }
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = total_ > 0 ? done / total_ : 1.0;
  const double eta = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
  std::fprintf(stderr, "%s%s: %5.1f%% (%.3g/%.3g) elapsed %.1fs, left ~%.1fs%s",
               terminal_ ? "\r" : "", label_.c_str(), 100.0 * frac, done, total_, elapsed, eta,
               terminal_ ? "   " : "\n");
  std::fflush(stderr);
}

void Progress::Finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  if (terminal_) std::fprintf(stderr, "\n");
}

}  // namespace efish
