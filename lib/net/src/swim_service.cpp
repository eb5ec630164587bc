// The swimming service: the coupled loop (efish/sim/coupled_loop.h) with ZeroMQ links to the
// electric and sensorimotor services, a command socket (start, pause, resume, stop, reset,
// status), the lockstep or real-time clock, and per-tick latency figures.
#include <algorithm>
#include <cmath>
#include <csignal>
#include <limits>
#include <optional>
#include <thread>

#include "efish/core/error.h"
#include "efish/net/protocol.h"
#include "efish/net/services.h"
#include "efish/sim/coupled_loop.h"
#include "peer.h"
#include "transport.h"

namespace efish::net {

namespace {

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

// The loop's links to the other two services.
class RemoteElectric : public sim::ElectricLink {
 public:
  RemoteElectric(Peer& peer, const scenario::NetworkOptions& o) : peer_(peer), o_(o) {}
  std::optional<sim::ElectricSample> Exchange(const sim::BodySample& body,
                                              const CoresFree&) override {
    Json solve = Message("solve");
    solve["body"] = ToJson(body);
    const Json r = peer_.Call(solve, o_.timeout_s);
    try {
      return ElectricFromJson(Object(r, "currents", "currents"), "currents");
    } catch (const ProtocolError& e) {
      throw PeerFailed(std::string("the electric service sent bad currents: ") + e.what());
    }
  }

 private:
  Peer& peer_;
  const scenario::NetworkOptions& o_;
};

class RemoteControl : public sim::ControlLink {
 public:
  RemoteControl(Peer& peer, const scenario::NetworkOptions& o) : peer_(peer), o_(o) {}
  sim::ControlReport Update(const sim::BodySample& body, const control::GaitCommand& gait,
                            const sim::ElectricSample* solved) override {
    Json sense = Message("sense");
    sense["t_s"] = body.t_s;
    sense["body"] = ToJson(body);
    sense["gait"] = ToJson(gait);
    sense["currents"] = solved ? ToJson(*solved) : Json(nullptr);
    const Json c = peer_.Call(sense, o_.timeout_s);
    sim::ControlReport r;
    try {
      r = ReportFromJson(c, "command");
    } catch (const ProtocolError& e) {
      throw PeerFailed(std::string("the control service sent a bad command: ") + e.what());
    }
    // command.t_s is optional; when given it must be the sense request's.
    if (c.contains("t_s") && !(c["t_s"].is_number() && c["t_s"].get<double>() == body.t_s)) {
      throw PeerFailed("the control service answered the sense of t_s = " + Json(body.t_s).dump() +
                       " with a command for t_s = " + c["t_s"].dump() +
                       " (command.t_s must copy sense.t_s, or be left out)");
    }
    // A controller that leaves out the diagnostics: the raw currents are still the run's
    // record (the latest solve, held between solves as the C++ controller does).
    if (solved) last_I_ = solved->I;
    if (std::all_of(r.I.begin(), r.I.end(), [](double x) { return std::isnan(x); })) r.I = last_I_;
    return r;
  }

 private:
  Peer& peer_;
  const scenario::NetworkOptions& o_;
  control::Currents last_I_ = NanCurrents();
  static control::Currents NanCurrents() {
    control::Currents c;
    c.fill(std::numeric_limits<double>::quiet_NaN());
    return c;
  }
};

}  // namespace

SwimRun ServeSwim(const scenario::Scenario& s, const std::function<void(double)>& progress,
                  bool shutdown_peers,
                  const std::function<void(const CsvTable& series)>& recorded) {
  const scenario::NetworkOptions& o = s.network;
  sim::SwimPart swim(s);
  zmq::context_t ctx(1);
  zmq::socket_t commands(ctx, zmq::socket_type::rep);
  Harden(commands, o);
  Bind(commands, o.swim_endpoint, o, "network.swim_endpoint");
  Peer electric(ctx, "electric", o.electric_endpoint, o);
  Peer control(ctx, "control", o.control_endpoint, o);
  RemoteElectric electric_link(electric, o);
  RemoteControl control_link(control, o);
  sim::CoupledLoop loop(swim, electric_link, control_link);
  std::string end_reason;  // set when something other than the swimming part ends the run
  Log("swim", "commands on " + o.swim_endpoint + "; electric at " + o.electric_endpoint +
                  ", control at " + o.control_endpoint + "; clock " +
                  (o.clock == efish::scenario::Clock::kRealtime ? "realtime" : "lockstep"));

  SwimRun run;
  run.net.clock = o.clock == efish::scenario::Clock::kRealtime ? "realtime" : "lockstep";
  std::vector<double> latencies;
  RunState state = o.autostart ? RunState::kRunning : RunState::kWaiting;
  bool reset_requested = false;
  const std::string digest = scenario::ScenarioDigest(s);
  auto ping_all = [&](const char* type) {
    for (Peer* p : {&electric, &control}) p->Call(Message(type), o.timeout_s);
  };
  // Serves the command socket; `wait` > 0 blocks up to that long for one command.
  auto serve_commands = [&](std::chrono::milliseconds wait) {
    auto parts = Receive(commands, wait);
    if (!parts) return;
    Json seq = nullptr, reply;
    try {
      if (parts->size() != 1) throw ProtocolError("malformed", "expected one frame");
      seq = ReadableSeq((*parts)[0].to_string_view(), MaxBytes(o));
      const Json req = ParseMessage((*parts)[0].to_string_view(), MaxBytes(o));
      const std::string type = req["type"];
      reply = Message("ok");
      if (type == "start" || type == "resume") {
        // start leaves `waiting` (network.autostart: false), resume leaves `paused`.
        const RunState from = type == "start" ? RunState::kWaiting : RunState::kPaused;
        if (state != from) {
          throw ProtocolError("state", "cannot " + type + " while " + StateName(state) +
                                           (type == "resume" && state == RunState::kWaiting
                                                ? " (the run has not started: send start)"
                                                : ""));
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

  // The handshake: each peer answers `hello` as soon as it is bound, and says "ready": true
  // once its part is built (a peer that does not say is taken as ready); both must run the
  // scenario this service runs unless network.allow_other_scenarios.
  auto handshake = [&] {
    const auto t0 = SteadyClock::now();
    for (Peer* p : {&electric, &control}) {
      bool said_waiting = false;
      for (;;) {
        const double left = o.startup_timeout_s - Seconds(SteadyClock::now() - t0);
        if (left <= 0) {
          throw PeerLost("the " + p->name() + " service at the " + p->name() +
                         " endpoint was not ready within network.startup_timeout_s = " +
                         Json(o.startup_timeout_s).dump() + " s");
        }
        const Json r = p->Call(Message("hello"), left);
        const auto service = r.find("service"), ready = r.find("ready");
        if (service != r.end() && *service != p->name()) {
          throw PeerFailed("the service at the " + p->name() + " endpoint says it is " +
                           service->dump());
        }
        if (ready != r.end() && !ready->is_boolean()) {
          throw PeerFailed("the " + p->name() + " service's hello has \"ready\": " + ready->dump() +
                           " (expected true or false)");
        }
        // An empty digest is an absent one: clients of the earlier protocol sent it so.
        const auto peer_digest = r.find("scenario_digest");
        const bool checked = peer_digest != r.end() &&
                             !(peer_digest->is_string() && peer_digest->get<std::string>().empty());
        if (checked && *peer_digest != digest && !o.allow_other_scenarios) {
          throw PeerFailed("the " + p->name() + " service runs another scenario (scenario_digest " +
                           r["scenario_digest"].dump() + ", this one " + digest +
                           "): start all three from the same file and --set options, or set "
                           "network.allow_other_scenarios: true");
        }
        if (ready == r.end() || ready->get<bool>()) break;
        if (!said_waiting) Log("swim", "waiting for the " + p->name() + " service to be ready");
        said_waiting = true;
        serve_commands(std::chrono::milliseconds(200));
        if (StopSignal()) throw Interrupted{};
      }
    }
  };

  auto run_start = SteadyClock::now();
  try {
    handshake();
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
    sim::LoopHooks hooks;
    hooks.before_tick = [&] {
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
        end_reason = "stopped by command";
        return false;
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
      if (o.clock == efish::scenario::Clock::kRealtime) {
        std::this_thread::sleep_until(w0 + std::chrono::duration_cast<SteadyClock::duration>(
                                               std::chrono::duration<double>(swim.time())));
      }
      return true;
    };
    hooks.after_tick = [&](const sim::TickInfo& tick) {
      const double latency = 1e3 * tick.exchange_s;
      latencies.push_back(latency);
      ++run.net.ticks;
      last_ping = SteadyClock::now();
      double late = std::nan("");
      if (o.clock == efish::scenario::Clock::kRealtime && tick.more) {
        late = Seconds(SteadyClock::now() - w0) - swim.time();
        if (late > 0) {
          ++run.net.missed_deadlines;
          run.net.max_lateness_ms = std::max(run.net.max_lateness_ms, 1e3 * late);
        }
      }
      run.net.per_tick.AddRow({tick.body.t_s, latency, 1e3 * tick.solve_s, 1e3 * late});
    };
    hooks.progress = progress;
    hooks.recorded = recorded;
    loop.Run(hooks);
  } catch (const PeerLost& e) {
    Log("swim", std::string(e.what()) + "; stopping and writing the outputs so far");
    run.exit_status = kExitPeerLost;
    end_reason = std::string("peer lost: ") + e.what();
  } catch (const PeerFailed& e) {
    Log("swim", std::string(e.what()) + "; stopping and writing the outputs so far");
    run.exit_status = kExitPeerError;
    end_reason = std::string("peer error: ") + e.what();
  } catch (const Interrupted&) {
    const int sig = StopSignal();
    Log("swim", std::string("interrupted by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
                    "; writing the outputs so far");
    run.exit_status = 128 + sig;
    end_reason = sig == SIGINT ? "interrupted (SIGINT)" : "interrupted (SIGTERM)";
  }
  // The run's outputs, whatever ended it.
  sim::SimulationResult r = loop.Result();
  if (!end_reason.empty()) r.end_reason = end_reason;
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
