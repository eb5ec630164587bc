#include "server.h"

#include <csignal>

#include "efish/net/services.h"

namespace efish::net {

int Server::Run(const std::function<Json(const Json&)>& handle,
                const std::function<bool()>& ready) {
  auto last = SteadyClock::now();
  bool in_run = false, warned = false, was_ready = false;
  // "ready" is logged before any reply that could say so: checked again once a request is in,
  // since the preparation may have ended while the loop waited for it.
  auto log_ready = [&] {
    if (!was_ready && ready()) {
      was_ready = true;
      Log(name_, "ready");
    }
  };
  for (;;) {
    if (const int sig = StopSignal()) {
      Log(name_, std::string("stopping on ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
                     (was_ready || ready() ? "" : " (once the preparation in progress ends)"));
      return 128 + sig;
    }
    log_ready();
    auto parts = Receive(sock_, std::chrono::milliseconds(100));
    if (!parts) {
      const double idle = Seconds(SteadyClock::now() - last);
      // Twice the timeout: the swimming service itself may be waiting that long for the
      // other peer before it gives up and says goodbye.
      if (in_run && !warned && idle > 2 * o_.timeout_s + 1) {
        warned = true;
        Log(name_, "no request from the swimming service for " +
                       std::to_string(static_cast<int>(idle)) + " s (peer lost?); " +
                       (o_.on_peer_loss == scenario::PeerLoss::kStop ? "stopping" : "waiting"));
        if (o_.on_peer_loss == scenario::PeerLoss::kStop) return kExitPeerLost;
      }
      continue;
    }
    log_ready();
    last = SteadyClock::now();
    warned = false;
    Json seq = nullptr, reply;
    bool shutdown = false;
    const std::string_view frame =
        parts->size() == 1 ? (*parts)[0].to_string_view() : std::string_view();
    if (!frame.empty() && frame == last_request_) {
      // A resent request (its reply, or the first copy, was lost): the same answer again, not
      // a second update.
      sock_.send(zmq::buffer(last_reply_), zmq::send_flags::none);
      continue;
    }
    try {
      if (parts->size() != 1) {
        throw ProtocolError("malformed",
                            "expected one frame, got " + std::to_string(parts->size()));
      }
      seq = ReadableSeq(frame, MaxBytes(o_));
      const Json req = ParseMessage(frame, MaxBytes(o_));
      const std::string type = req["type"];
      if (type == "shutdown") {
        reply = Message("ok");
        shutdown = true;
      } else if (type == "ping") {
        reply = Message("pong");
      } else if (type == "hello") {
        reply = handle(req);
      } else if (!ready()) {  // cheap: an atomic load
        throw ProtocolError("not_ready", "the " + name_ +
                                             " service is still preparing; ask `hello` until "
                                             "it says \"ready\": true");
      } else {
        reply = handle(req);
        in_run = true;
      }
    } catch (const ProtocolError& e) {
      Log(name_, "rejected a message (" + e.code() + "): " + e.what());
      reply = ErrorMessage(e.code(), e.what(), seq);
    } catch (const InputError& e) {
      // A request the service cannot serve as sent (e.g. a body across the tank's wall): the
      // sender's mistake, like a bad field.
      Log(name_, std::string("rejected a message (bad_field): ") + e.what());
      reply = ErrorMessage("bad_field", e.what(), seq);
    } catch (const std::exception& e) {
      Log(name_, std::string("could not serve a request: ") + e.what());
      reply = ErrorMessage("internal", e.what(), seq);
    }
    reply["seq"] = seq;
    const std::string text = reply.dump();
    if (!seq.is_null() && reply["type"] != "error") {
      last_request_ = std::string(frame);
      last_reply_ = text;
    }
    sock_.send(zmq::buffer(text), zmq::send_flags::none);
    if (shutdown) {
      Log(name_, "shutdown requested; bye");
      return 0;
    }
  }
}

}  // namespace efish::net
