#include "efish/net/services.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <optional>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "efish/core/error.h"
#include "efish/net/protocol.h"
#include "efish/sim/robot_geometry.h"

namespace efish::net {

namespace {

using SteadyClock = std::chrono::steady_clock;

std::atomic<int> g_stop_signal{0};

extern "C" void OnStopSignal(int sig) {
  g_stop_signal.store(sig);
}

double Seconds(SteadyClock::duration d) {
  return std::chrono::duration<double>(d).count();
}

void Log(const std::string& who, const std::string& text) {
  std::fprintf(stderr, "efish serve %s: %s\n", who.c_str(), text.c_str());
  std::fflush(stderr);
}

std::size_t MaxBytes(const NetworkOptions& o) {
  return static_cast<std::size_t>(o.max_message_bytes);
}

// Frames far beyond the protocol limit are dropped by libzmq itself (the connection is closed)
// so that a hostile peer cannot make a service allocate without bound; frames between the two
// limits get a `too_large` reply.
// A ZAP domain makes libzmq refuse peers that speak the unversioned ZMTP 1.0 / 2.0 framings
// (there is no ZAP handler, so ZMTP 3 peers are let in as before). Without it, arbitrary bytes on
// the port are read as ZMTP 1.0 frames; a garbage multi-part message cut off by its sender's
// disconnect then swallowed the next genuine request (seen as a lost ping in the fault test).
void Harden(zmq::socket_t& s, const NetworkOptions& o) {
  s.set(zmq::sockopt::linger, 0);
  s.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(16 * MaxBytes(o)));
  s.set(zmq::sockopt::zap_domain, "efish");
}

void Bind(zmq::socket_t& s, const std::string& endpoint, const NetworkOptions& o,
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

  int Run(const std::function<Json(const Json&)>& handle) {
    auto last = SteadyClock::now();
    bool in_run = false, warned = false;
    for (;;) {
      if (const int sig = StopSignal()) {
        Log(name_, std::string("stopping on ") + (sig == SIGINT ? "SIGINT" : "SIGTERM"));
        return 128 + sig;
      }
      auto parts = Receive(sock_, std::chrono::milliseconds(100));
      if (!parts) {
        const double idle = Seconds(SteadyClock::now() - last);
        // Twice the timeout: the swimming service itself may be waiting that long for the
        // other peer before it gives up and says goodbye.
        if (in_run && !warned && idle > 2 * o_.timeout_s + 1) {
          warned = true;
          Log(name_, "no request from the swimming service for " +
                         std::to_string(static_cast<int>(idle)) + " s (peer lost?); " +
                         (o_.on_peer_loss == PeerLoss::kStop ? "stopping" : "waiting"));
          if (o_.on_peer_loss == PeerLoss::kStop) return kExitPeerLost;
        }
        continue;
      }
      last = SteadyClock::now();
      warned = false;
      Json seq = nullptr, reply;
      std::string type;
      bool shutdown = false;
      try {
        if (parts->size() != 1) {
          throw ProtocolError("malformed",
                              "expected one frame, got " + std::to_string(parts->size()));
        }
        const Json req = ParseMessage((*parts)[0].to_string_view(), MaxBytes(o_));
        if (req.contains("seq")) seq = req["seq"];
        type = req["type"];
        if (!seq.is_null() && seq == last_seq_ && type == last_type_) {
          // A resent request (its reply, or the first copy, was lost): the same answer again,
          // not a second update.
          sock_.send(zmq::buffer(last_reply_), zmq::send_flags::none);
          continue;
        }
        if (type == "shutdown") {
          reply = Message("ok");
          shutdown = true;
        } else if (type == "ping") {
          reply = Message("pong");
        } else {
          reply = handle(req);
          if (type != "hello") in_run = true;
        }
      } catch (const ProtocolError& e) {
        Log(name_, "rejected a message (" + e.code() + "): " + e.what());
        reply = ErrorMessage(e.code(), e.what(), seq);
      } catch (const std::exception& e) {
        Log(name_, std::string("could not serve a request: ") + e.what());
        reply = ErrorMessage("internal", e.what(), seq);
      }
      reply["seq"] = seq;
      const std::string text = reply.dump();
      if (!seq.is_null() && reply["type"] != "error") {
        last_seq_ = seq;
        last_type_ = type;
        last_reply_ = text;
      }
      sock_.send(zmq::buffer(text), zmq::send_flags::none);
      if (shutdown) {
        Log(name_, "shutdown requested; bye");
        return 0;
      }
    }
  }

 private:
  std::string name_;
  NetworkOptions o_;
  zmq::context_t ctx_;
  zmq::socket_t sock_;
  Json last_seq_ = nullptr;  // the last request served with a seq, and its reply
  std::string last_type_, last_reply_;
};

Json Hello(const std::string& service, const Scenario& s) {
  Json m = Message("hello");
  m["service"] = service;
  m["scenario"] = s.name;
  m["scenario_digest"] = ScenarioDigest(s);
  return m;
}

[[noreturn]] void UnknownType(const std::string& service, const std::string& type) {
  throw ProtocolError("unknown_type", "the " + service + " service does not serve '" + type + "'");
}

}  // namespace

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

int ServeElectric(const Scenario& s) {
  ElectricPart part(s);
  const RobotGeometry geometry = RobotGeometryOf(s);
  // A warm-up solve at the start pose (the first solve allocates and touches the blocks), so
  // that a real-time run does not miss its first deadline.
  part.Solve({0.0,
              {s.robot.start.position_m, DegToRad(s.robot.start.heading_deg)},
              {DegToRad(s.robot.joints_deg[0]), DegToRad(s.robot.joints_deg[1])},
              0.0});
  Server server("electric", s.network.electric_endpoint, "network.electric_endpoint", s.network);
  return server.Run([&](const Json& req) -> Json {
    const std::string type = req["type"];
    if (type == "hello") return Hello("electric", s);
    if (type == "reset") return Message("ok");  // the electric part keeps no run state
    if (type != "solve") UnknownType("electric", type);
    const BodySample body = BodyFromJson(Object(req, "body", "solve"), "solve.body");
    Json reply = Message("currents");
    reply["currents"] = ToJson(part.Solve(body));
    if (req.value("contour", false)) {
      Json c = Json::array();
      for (const Vec2& p : RobotOutline(geometry, body.nose, body.q_rad).vertices)
        c.push_back({p.x(), p.y()});
      reply["contour_m"] = c;
    }
    return reply;
  });
}

int ServeControl(const Scenario& s, const std::string& free_space_out) {
  ControlPart part(s, free_space_out);
  Server server("control", s.network.control_endpoint, "network.control_endpoint", s.network);
  double last_t = -1.0;
  return server.Run([&](const Json& req) -> Json {
    const std::string type = req["type"];
    if (type == "hello") return Hello("control", s);
    if (type == "reset") {
      part.Reset();
      last_t = -1.0;
      return Message("ok");
    }
    if (type != "sense") UnknownType("control", type);
    const double t = Number(req, "t_s", "sense");
    std::optional<ElectricSample> e;
    if (req.contains("currents") && !req["currents"].is_null())
      e = ElectricFromJson(req["currents"], "sense.currents");
    if (e && !(e->t_s > last_t)) {
      throw ProtocolError("state", "sense.currents.t_s = " + std::to_string(e->t_s) +
                                       " is not after the previous solve (" +
                                       std::to_string(last_t) + "); send reset to start over");
    }
    if (e) last_t = e->t_s;
    Json reply = Message("command");
    reply.update(ToJson(part.Update(t, e ? &*e : nullptr)));
    reply["t_s"] = t;
    return reply;
  });
}

// ---------------------------------------------------------------------------------------------
// The swimming service.

namespace {

struct PeerLost : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct PeerFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct Interrupted {};

// One peer service, over a DEALER socket (lazy-pirate: on a timeout in `wait` mode the socket is
// rebuilt and the request sent again, so no stale request stays queued).
class Peer {
 public:
  Peer(zmq::context_t& ctx, std::string name, std::string endpoint, const NetworkOptions& o)
      : ctx_(ctx), name_(std::move(name)), endpoint_(std::move(endpoint)), o_(o) {
    Connect();
  }
  const std::string& name() const { return name_; }

  /// Sends the request and returns the reply with the same `seq`. `last`: a farewell call
  /// (shutdown) that neither waits for a lost peer nor stops on a signal.
  Json Call(Json req, double timeout_s, bool last = false) {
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
        if (last || o_.on_peer_loss == PeerLoss::kStop) throw PeerLost(what);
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
      if (!reply.contains("seq") || reply["seq"] != seq_) continue;  // a stale reply
      if (reply["type"] == "error") {
        throw PeerFailed("the " + name_ + " service answered '" + std::string(req["type"]) +
                         "' with an error (" + reply.value("code", std::string("?")) +
                         "): " + reply.value("message", std::string("")));
      }
      return reply;
    }
  }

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
  NetworkOptions o_;
  std::unique_ptr<zmq::socket_t> sock_;
  long long seq_ = 0;
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = p * (v.size() - 1);
  const std::size_t k = static_cast<std::size_t>(pos);
  const double f = pos - k;
  return k + 1 < v.size() ? (1 - f) * v[k] + f * v[k + 1] : v[k];
}

enum class RunState { kWaiting, kRunning, kPaused, kStopped };

const char* StateName(RunState s) {
  switch (s) {
    case RunState::kWaiting:
      return "waiting";
    case RunState::kRunning:
      return "running";
    case RunState::kPaused:
      return "paused";
    case RunState::kStopped:
      return "stopped";
  }
  return "?";
}

}  // namespace

SwimRun ServeSwim(const Scenario& s, const std::function<void(double)>& progress,
                  bool shutdown_peers) {
  const NetworkOptions& o = s.network;
  SwimPart swim(s);
  zmq::context_t ctx(1);
  zmq::socket_t commands(ctx, zmq::socket_type::rep);
  Harden(commands, o);
  Bind(commands, o.swim_endpoint, o, "network.swim_endpoint");
  Peer electric(ctx, "electric", o.electric_endpoint, o);
  Peer control(ctx, "control", o.control_endpoint, o);
  Log("swim", "commands on " + o.swim_endpoint + "; electric at " + o.electric_endpoint +
                  ", control at " + o.control_endpoint + "; clock " +
                  (o.clock == efish::Clock::kRealtime ? "realtime" : "lockstep"));

  SwimRun run;
  run.net.clock = o.clock == efish::Clock::kRealtime ? "realtime" : "lockstep";
  std::vector<double> latencies;
  RunState state = o.autostart ? RunState::kRunning : RunState::kWaiting;
  bool reset_requested = false;
  const std::string digest = ScenarioDigest(s);
  auto ping_all = [&](const char* type) {
    for (Peer* p : {&electric, &control}) {
      const bool hello = std::string(type) == "hello";
      const Json r = p->Call(Message(type), hello ? o.startup_timeout_s : o.timeout_s);
      if (!hello) continue;
      if (r.value("service", std::string(p->name())) != p->name()) {
        throw PeerFailed("the service at the " + p->name() + " endpoint says it is '" +
                         r.value("service", std::string()) + "'");
      }
      if (r.contains("scenario_digest") && r["scenario_digest"] != digest) {
        Log("swim", "warning: the " + p->name() + " service runs a different scenario (digest " +
                        r["scenario_digest"].dump() + " vs " + digest + ")");
      }
    }
  };
  // Serves the command socket; `wait` > 0 blocks up to that long for one command.
  auto serve_commands = [&](std::chrono::milliseconds wait) {
    auto parts = Receive(commands, wait);
    if (!parts) return;
    Json seq = nullptr, reply;
    try {
      if (parts->size() != 1) throw ProtocolError("malformed", "expected one frame");
      const Json req = ParseMessage((*parts)[0].to_string_view(), MaxBytes(o));
      if (req.contains("seq")) seq = req["seq"];
      const std::string type = req["type"];
      reply = Message("ok");
      if (type == "start" || type == "resume") {
        if (state != RunState::kWaiting && state != RunState::kPaused) {
          throw ProtocolError("state", "cannot " + type + " while " + StateName(state));
        }
        state = RunState::kRunning;
      } else if (type == "pause") {
        if (state != RunState::kRunning) {
          throw ProtocolError("state", std::string("cannot pause while ") + StateName(state));
        }
        state = RunState::kPaused;
      } else if (type == "stop") {
        state = RunState::kStopped;
      } else if (type == "reset") {
        reset_requested = true;
      } else if (type == "status" || type == "hello" || type == "ping") {
        reply = Message(type == "ping" ? "pong" : "status");
        reply["service"] = "swim";
        reply["state"] = StateName(state);
        reply["t_s"] = swim.time();
        reply["ticks"] = run.net.ticks;
        reply["missed_deadlines"] = run.net.missed_deadlines;
      } else {
        throw ProtocolError("unknown_type", "the swim service does not serve '" + type + "'");
      }
      Log("swim", "command '" + type + "' -> " + StateName(state));
    } catch (const ProtocolError& e) {
      Log("swim", "rejected a command (" + e.code() + "): " + e.what());
      reply = ErrorMessage(e.code(), e.what(), seq);
    }
    reply["seq"] = seq;
    commands.send(zmq::buffer(reply.dump()), zmq::send_flags::none);
  };

  auto run_start = SteadyClock::now();
  try {
    ping_all("hello");
    Log("swim", "electric and control services answered; " +
                    std::string(state == RunState::kWaiting ? "waiting for 'start'" : "starting"));
    auto last_ping = SteadyClock::now();
    while (state == RunState::kWaiting) {
      serve_commands(std::chrono::milliseconds(100));
      if (StopSignal()) throw Interrupted{};
      if (Seconds(SteadyClock::now() - last_ping) > o.timeout_s / 3) {
        ping_all("ping");  // keeps the peers' idle watch quiet
        last_ping = SteadyClock::now();
      }
    }
    auto w0 = SteadyClock::now();  // wall time of t = 0 (realtime)
    run_start = w0;
    for (;;) {
      serve_commands(std::chrono::milliseconds(0));
      while (state == RunState::kPaused) {
        const auto p0 = SteadyClock::now();
        serve_commands(std::chrono::milliseconds(100));
        if (StopSignal()) throw Interrupted{};
        if (Seconds(SteadyClock::now() - last_ping) > o.timeout_s / 3) {
          ping_all("ping");
          last_ping = SteadyClock::now();
        }
        w0 += SteadyClock::now() - p0;  // paused time does not count against the deadlines
      }
      if (state == RunState::kStopped) {
        run.result.end_reason = "stopped by command";
        break;
      }
      if (reset_requested) {
        reset_requested = false;
        swim.Reset();
        ping_all("reset");
        latencies.clear();
        const std::string clock = run.net.clock;
        run.net = NetworkStats{};
        run.net.clock = clock;
        w0 = SteadyClock::now();
      }
      if (StopSignal()) throw Interrupted{};
      if (o.clock == efish::Clock::kRealtime) {
        std::this_thread::sleep_until(w0 + std::chrono::duration_cast<SteadyClock::duration>(
                                               std::chrono::duration<double>(swim.time())));
      }
      const SwimPart::Tick tick = swim.BeginTick();
      if (tick.left_tank) break;
      const BodySample body = swim.Body();
      const auto l0 = SteadyClock::now();
      Json sense = Message("sense");
      sense["t_s"] = body.t_s;
      sense["body"] = ToJson(body);
      sense["gait"] = ToJson(swim.command());
      sense["currents"] = nullptr;
      double solve_s = 0.0;
      if (tick.contact.empty()) {
        Json solve = Message("solve");
        solve["body"] = ToJson(body);
        const Json r = electric.Call(solve, o.timeout_s);
        const ElectricSample e = ElectricFromJson(Object(r, "currents", "currents"), "currents");
        ++run.result.electric_solves;
        run.result.elements = std::max(run.result.elements, e.elements);
        run.result.electric_time_s += e.solve_s;
        solve_s = e.solve_s;
        sense["currents"] = ToJson(e);
      }
      const Json c = control.Call(sense, o.timeout_s);
      ControlReport report;
      try {
        report = ReportFromJson(c, "command");
      } catch (const ProtocolError& e) {
        throw PeerFailed(std::string("the control service sent a bad command: ") + e.what());
      }
      const double latency = 1e3 * Seconds(SteadyClock::now() - l0);
      latencies.push_back(latency);
      ++run.net.ticks;
      last_ping = SteadyClock::now();
      const bool stop = swim.EndTick(tick, report);
      if (progress) progress(body.t_s);
      const bool more = !stop && swim.Advance();
      double late = std::nan("");
      if (o.clock == efish::Clock::kRealtime && more) {
        late = Seconds(SteadyClock::now() - w0) - swim.time();
        if (late > 0) {
          ++run.net.missed_deadlines;
          run.net.max_lateness_ms = std::max(run.net.max_lateness_ms, 1e3 * late);
        }
      }
      run.net.per_tick.AddRow({body.t_s, latency, 1e3 * solve_s, 1e3 * late});
      if (!more) break;
    }
  } catch (const PeerLost& e) {
    Log("swim", std::string(e.what()) + "; stopping and writing the outputs so far");
    run.exit_status = kExitPeerLost;
    run.result.end_reason = std::string("peer lost: ") + e.what();
  } catch (const PeerFailed& e) {
    Log("swim", std::string(e.what()) + "; stopping and writing the outputs so far");
    run.exit_status = kExitPeerError;
    run.result.end_reason = std::string("peer error: ") + e.what();
  } catch (const Interrupted&) {
    const int sig = StopSignal();
    Log("swim", std::string("interrupted by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
                    "; writing the outputs so far");
    run.exit_status = 128 + sig;
    run.result.end_reason = sig == SIGINT ? "interrupted (SIGINT)" : "interrupted (SIGTERM)";
  }
  // The run's outputs, whatever ended it.
  SimulationResult r = swim.Result();
  r.electric_solves = run.result.electric_solves;
  r.elements = run.result.elements;
  r.electric_time_s = run.result.electric_time_s;
  if (!run.result.end_reason.empty()) r.end_reason = run.result.end_reason;
  r.wall_time_s = Seconds(SteadyClock::now() - run_start);
  r.realtime_factor = r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0;
  run.result = std::move(r);
  run.net.latency_p50_ms = Percentile(latencies, 0.5);
  run.net.latency_p99_ms = Percentile(latencies, 0.99);
  run.net.latency_max_ms =
      latencies.empty() ? 0.0 : *std::max_element(latencies.begin(), latencies.end());
  if (shutdown_peers) {
    for (Peer* p : {&electric, &control}) {
      try {
        p->Call(Message("shutdown"), std::min(1.0, o.timeout_s), /*last=*/true);
      } catch (...) {
        // A peer already gone (or the one that failed): nothing to shut down.
      }
    }
  }
  return run;
}

}  // namespace efish::net
