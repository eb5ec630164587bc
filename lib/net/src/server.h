// Private to efish_net: the request loop of the electric and sensorimotor services (a REP
// socket; resent requests answered from a one-reply cache; idle watch for a lost peer).
#pragma once

#include <functional>
#include <string>
#include <zmq.hpp>

#include "efish/net/protocol.h"
#include "efish/sim/scenario.h"
#include "transport.h"

namespace efish::net {

// A REP-socket request loop shared by the electric and sensorimotor services. `handle`
// answers one parsed request (throws ProtocolError for the sender's mistakes).
class Server {
 public:
  Server(std::string name, const std::string& endpoint, const std::string& key,
         const NetworkOptions& o)
      : name_(std::move(name)), o_(o), ctx_(1), sock_(ctx_, zmq::socket_type::rep) {
    Harden(sock_, o);
    Bind(sock_, endpoint, o, key);
    Log(name_,
        "listening on " + endpoint + " (protocol efish/" + std::to_string(kProtocolVersion) + ")");
  }

  /// Serves requests until shutdown, a stop signal or a lost peer; returns the exit status.
  int Run(const std::function<Json(const Json&)>& handle);

 private:
  std::string name_;
  NetworkOptions o_;
  zmq::context_t ctx_;
  zmq::socket_t sock_;
  Json last_seq_ = nullptr;  // the last request served with a seq, and its reply
  std::string last_type_, last_reply_;
};

}  // namespace efish::net
