#include "peer.h"

#include <algorithm>
#include <zmq_addon.hpp>

#include "efish/net/services.h"

namespace efish::net {

Json Peer::Call(Json req, double timeout_s, bool last) {
  req["seq"] = ++seq_;
  const std::string payload = req.dump();
  Send(payload);
  auto sent = SteadyClock::now();
  int resends = 0;
  for (;;) {
    if (!last && StopSignal()) throw Interrupted{};
    auto parts = Receive(*sock_, std::chrono::milliseconds(50));
    if (!parts) {
      const double waited = Seconds(SteadyClock::now() - sent);
      if (waited < timeout_s) {
        // libzmq can drop a request when a broken connection to the peer (e.g. a client
        // that sent garbage) closes at the wrong moment: send it again now and then; the
        // peers answer a repeated seq with the cached reply, so this is idempotent.
        const double resend = std::min(1.0, timeout_s / 4);
        if (waited > resend * (resends + 1)) {
          ++resends;
          Send(payload);
        }
        continue;
      }
      const std::string what = "the " + name_ + " service at " + endpoint_ +
                               " did not reply within " + Format(timeout_s) + " s";
      if (last || o_.on_peer_loss == scenario::PeerLoss::kStop) throw PeerLost(what);
      Log("swim", what + "; waiting (network.on_peer_loss: wait)");
      Connect();
      Send(payload);
      sent = SteadyClock::now();
      resends = 0;
      continue;
    }
    // DEALER <- REP: [empty delimiter, payload].
    if (parts->size() != 2 || !(*parts)[0].empty()) {
      Log("swim", "ignored a reply of " + std::to_string(parts->size()) + " frames from the " +
                      name_ + " service");
      continue;
    }
    Json reply;
    try {
      reply = ParseMessage((*parts)[1].to_string_view(), MaxBytes(o_));
    } catch (const ProtocolError& e) {
      throw PeerFailed("the " + name_ + " service sent a bad reply (" + e.code() +
                       "): " + e.what());
    }
    const auto seq = reply.find("seq");
    if (seq != reply.end() && seq->is_number_integer() && seq->get<long long>() < seq_) {
      continue;  // a late reply to an earlier request (or to a resent copy of it)
    }
    if (seq == reply.end() || !seq->is_number_integer() || seq->get<long long>() != seq_) {
      throw PeerFailed("the " + name_ + " service answered request seq " + std::to_string(seq_) +
                       " ('" + std::string(req["type"]) + "') with seq " +
                       (seq == reply.end() ? std::string("missing") : seq->dump()) +
                       " (a reply must copy the request's seq)");
    }
    if (reply["type"] == "error") {
      auto text = [&](const char* key) {  // the fields as sent, whatever their type
        const auto it = reply.find(key);
        return it == reply.end() ? std::string("?")
               : it->is_string() ? it->get<std::string>()
                                 : it->dump();
      };
      throw PeerFailed("the " + name_ + " service answered '" + std::string(req["type"]) +
                       "' with an error (" + text("code") + "): " + text("message"));
    }
    return reply;
  }
}

}  // namespace efish::net
