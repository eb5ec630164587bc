// The three networked programs of the paper's framework (section III; docs/protocol.md), on
// ZeroMQ: the electric and sensorimotor services answer requests (REP sockets); the swimming
// service owns simulated time, asks them at every sensor tick (DEALER sockets) and takes
// commands (start, pause, resume, stop, reset, status) on its own REP socket.
#pragma once

#include <functional>
#include <string>

#include "efish/scenario/scenario.h"
#include "efish/sim/parts.h"

namespace efish::net {

/// Exit statuses of the services (besides 0 and 1 = bad input).
inline constexpr int kExitPeerLost = 4;
inline constexpr int kExitPeerError = 5;
/// 128 + signal number: stopped by SIGINT / SIGTERM (outputs written).

/// Installs SIGINT / SIGTERM handlers that ask the service loops to stop cleanly.
void InstallStopSignals();
/// The signal that asked to stop (0: none).
int StopSignal();

/// Runs the electric service on `network.electric_endpoint` until a `shutdown` message, a
/// signal, or (on_peer_loss: stop) no request from the swimming service for 2 timeout_s + 1 s
/// once a run has started. Returns the exit status.
int ServeElectric(const scenario::Scenario& scenario);
/// The sensorimotor service on `network.control_endpoint` (same life cycle).
int ServeControl(const scenario::Scenario& scenario, const std::string& free_space_out = "");

struct NetworkStats {
  std::string clock;            ///< lockstep | realtime
  long ticks = 0;               ///< sensor ticks exchanged
  long missed_deadlines = 0;    ///< realtime: ticks whose work ended after the next tick's time
  double latency_p50_ms = 0.0;  ///< body sent -> command received, per tick
  double latency_p99_ms = 0.0;
  double latency_max_ms = 0.0;
  double max_lateness_ms = 0.0;  ///< realtime: worst overrun of a deadline
  /// Per tick: t_s, latency_ms, solve_ms (electric service), lateness_ms (realtime, <= 0: on
  /// time).
  CsvTable per_tick{{"t_s", "latency_ms", "solve_ms", "lateness_ms"}};
};

struct SwimRun {
  sim::SimulationResult result;
  NetworkStats net;
  int exit_status = 0;
};

/// Runs the swimming service: binds `network.swim_endpoint`, connects to the other two, checks
/// they answer `hello`, then runs the scenario (paced by `network.clock`). Peer loss, an error
/// reply or a signal end the run with the outputs so far (see `exit_status`).
/// `shutdown_peers`: send `shutdown` to the other services at the end. `recorded`: after each
/// tick, with the series so far (the live viewer).
SwimRun ServeSwim(const scenario::Scenario& scenario, const std::function<void(double)>& progress,
                  bool shutdown_peers,
                  const std::function<void(const CsvTable& series)>& recorded = {});

}  // namespace efish::net
