#include "transport.h"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <zmq_addon.hpp>

#include "efish/core/error.h"
#include "efish/net/protocol.h"
#include "efish/net/services.h"

namespace efish::net {

namespace {
std::atomic<int> g_stop_signal{0};

extern "C" void OnStopSignal(int sig) {
  g_stop_signal.store(sig);
}

}  // namespace

double Seconds(SteadyClock::duration d) {
  return std::chrono::duration<double>(d).count();
}

void Log(const std::string& who, const std::string& text) {
  std::fprintf(stderr, "efish serve %s: %s\n", who.c_str(), text.c_str());
  std::fflush(stderr);
}

std::size_t MaxBytes(const scenario::NetworkOptions& o) {
  return static_cast<std::size_t>(o.max_message_bytes);
}

// Frames far beyond the protocol limit are dropped by libzmq itself (the connection is closed)
// so that a hostile peer cannot make a service allocate without bound; frames between the two
// limits get a `too_large` reply.
// A ZAP domain makes libzmq refuse peers that speak the unversioned ZMTP 1.0 / 2.0 framings
// (there is no ZAP handler, so ZMTP 3 peers are let in as before). Without it, arbitrary bytes on
// the port are read as ZMTP 1.0 frames; a garbage multi-part message cut off by its sender's
// disconnect then swallowed the next genuine request (seen as a lost ping in the fault test).
void Harden(zmq::socket_t& s, const scenario::NetworkOptions& o) {
  s.set(zmq::sockopt::linger, 0);
  s.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(16 * MaxBytes(o)));
  s.set(zmq::sockopt::zap_domain, "efish");
}

void Bind(zmq::socket_t& s, const std::string& endpoint, const scenario::NetworkOptions& o,
          const std::string& key) {
  CheckBindEndpoint(endpoint, o.allow_remote, key);
  try {
    s.bind(endpoint);
  } catch (const zmq::error_t& e) {
    throw InputError(key + ": cannot listen on " + endpoint + ": " + e.what());
  }
}

// Receives a whole multi-part message if one is ready within `wait`.
std::optional<std::vector<zmq::message_t>> Receive(zmq::socket_t& s,
                                                   std::chrono::milliseconds wait) {
  zmq::pollitem_t items[] = {{s.handle(), 0, ZMQ_POLLIN, 0}};
  try {
    zmq::poll(items, 1, wait);
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return std::nullopt;
    throw;
  }
  if (!(items[0].revents & ZMQ_POLLIN)) return std::nullopt;
  std::vector<zmq::message_t> parts;
  if (!zmq::recv_multipart(s, std::back_inserter(parts))) return std::nullopt;
  return parts;
}

void InstallStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int StopSignal() {
  return g_stop_signal.load();
}

}  // namespace efish::net
