// Private to efish_net: the request loop of the electric and sensorimotor services (a REP
// socket; a resent request answered from a one-reply cache; idle watch for a lost peer), and
// the preparation of a service's part on a worker thread while the loop already answers.
#pragma once

#include <atomic>
#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "efish/net/protocol.h"
#include "efish/scenario/scenario.h"
#include "transport.h"

namespace efish::net {

// Builds a service's part (a BEM scene to factor, a table to fill) on a worker thread, so that
// the service answers `hello` and `ping` from the moment it is bound (docs/protocol.md).
template <class T>
class Preparation {
 public:
  explicit Preparation(std::function<std::unique_ptr<T>()> make)
      : thread_([this, make = std::move(make)] {
          try {
            value_ = make();
          } catch (...) {
            error_ = std::current_exception();
          }
          done_.store(true, std::memory_order_release);
        }) {}
  Preparation(const Preparation&) = delete;
  Preparation& operator=(const Preparation&) = delete;
  ~Preparation() { thread_.join(); }

  /// True once the part is built; rethrows the exception of a build that failed.
  bool Ready() const {
    if (!done_.load(std::memory_order_acquire)) return false;
    if (error_) std::rethrow_exception(error_);
    return true;
  }
  /// The part (only once Ready()).
  T& get() { return *value_; }

 private:
  std::unique_ptr<T> value_;
  std::exception_ptr error_;
  std::atomic<bool> done_{false};
  std::thread thread_;  // last: it starts once the members above exist
};

// A REP-socket request loop shared by the electric and sensorimotor services. `handle`
// answers one parsed request (throws ProtocolError for the sender's mistakes).
class Server {
 public:
  /// Binds at once: the service answers `ping` (and `hello`, through `handle`) from here on.
  Server(std::string name, const std::string& endpoint, const std::string& key,
         const scenario::NetworkOptions& o)
      : name_(std::move(name)), o_(o), ctx_(1), sock_(ctx_, zmq::socket_type::rep) {
    Harden(sock_, o);
    Bind(sock_, endpoint, o, key);
    Log(name_,
        "listening on " + endpoint + " (protocol efish/" + std::to_string(kProtocolVersion) + ")");
  }

  /// Serves requests until shutdown, a stop signal or a lost peer; returns the exit status.
  /// While `ready()` is false (the part is still being prepared) only `hello`, `ping` and
  /// `shutdown` are served; other requests get a `not_ready` error. `ready` may throw (a
  /// preparation that failed): the exception leaves Run.
  int Run(const std::function<Json(const Json&)>& handle, const std::function<bool()>& ready);

 private:
  std::string name_;
  scenario::NetworkOptions o_;
  zmq::context_t ctx_;
  zmq::socket_t sock_;
  // The last request served with a seq (its exact bytes) and its reply: a resent copy of the
  // same request gets the same reply, any other request is served anew.
  std::string last_request_, last_reply_;
};

}  // namespace efish::net
