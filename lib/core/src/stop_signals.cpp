#include "efish/core/stop_signals.h"

#include <atomic>

namespace efish {

namespace {

std::atomic<int> g_caught{0};

void OnSignal(int signal) {
  g_caught.store(signal);
}

}  // namespace

StopSignals::StopSignals() {
  g_caught.store(0);
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &previous_int_);
  sigaction(SIGTERM, &sa, &previous_term_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &previous_int_, nullptr);
  sigaction(SIGTERM, &previous_term_, nullptr);
}

int StopSignals::Caught() {
  return g_caught.load();
}

const char* StopSignals::Name(int signal) {
  return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal";
}

}  // namespace efish
