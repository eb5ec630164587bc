// Private to efish_net: the swimming service's link to one peer service over a DEALER socket,
// resending lost requests (the peers answer a repeated seq from their cache).
#pragma once

#include <memory>
#include <string>
#include <zmq.hpp>

#include "efish/net/protocol.h"
#include "efish/scenario/scenario.h"
#include "transport.h"

namespace efish::net {

// One peer service, over a DEALER socket (lazy-pirate: on a timeout in `wait` mode the socket is
// rebuilt and the request sent again, so no stale request stays queued).
class Peer {
 public:
  Peer(zmq::context_t& ctx, std::string name, std::string endpoint,
       const scenario::NetworkOptions& o)
      : ctx_(ctx), name_(std::move(name)), endpoint_(std::move(endpoint)), o_(o) {
    Connect();
  }
  const std::string& name() const { return name_; }

  /// Sends the request and returns the reply with the same `seq`. `last`: a farewell call
  /// (shutdown) that neither waits for a lost peer nor stops on a signal.
  Json Call(Json req, double timeout_s, bool last = false);

 private:
  static std::string Format(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", x);
    return b;
  }
  void Connect() {
    sock_ = std::make_unique<zmq::socket_t>(ctx_, zmq::socket_type::dealer);
    Harden(*sock_, o_);
    sock_->connect(endpoint_);
  }
  void Send(const std::string& payload) {
    sock_->send(zmq::message_t(), zmq::send_flags::sndmore);
    sock_->send(zmq::buffer(payload), zmq::send_flags::none);
  }
  zmq::context_t& ctx_;
  std::string name_, endpoint_;
  scenario::NetworkOptions o_;
  std::unique_ptr<zmq::socket_t> sock_;
  long long seq_ = 0;
};

}  // namespace efish::net
