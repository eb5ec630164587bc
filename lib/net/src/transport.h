// Private to efish_net: the ZeroMQ plumbing every service shares (socket hardening, binding,
// polling receive, logging, the stop signals) and the errors of a peer.
#pragma once

#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "efish/scenario/scenario.h"

namespace efish::net {

using SteadyClock = std::chrono::steady_clock;

double Seconds(SteadyClock::duration d);
/// One line on stderr: "efish serve WHO: TEXT".
void Log(const std::string& who, const std::string& text);
std::size_t MaxBytes(const scenario::NetworkOptions& o);
/// Linger 0, a hard size limit far above the protocol's, and ZMTP 3 peers only.
void Harden(zmq::socket_t& s, const scenario::NetworkOptions& o);
/// Binds after the loopback check; an InputError naming `key` when it cannot.
void Bind(zmq::socket_t& s, const std::string& endpoint, const scenario::NetworkOptions& o,
          const std::string& key);
/// Receives a whole multi-part message if one is ready within `wait`.
std::optional<std::vector<zmq::message_t>> Receive(zmq::socket_t& s,
                                                   std::chrono::milliseconds wait);

/// A peer did not answer in time.
struct PeerLost : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// A peer answered with an error or with something that is not a valid reply.
struct PeerFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// A stop signal arrived while waiting.
struct Interrupted {};

}  // namespace efish::net
