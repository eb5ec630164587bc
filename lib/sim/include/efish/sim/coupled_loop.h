// The coupled tick loop, written once (docs/simulator.md): at every sensor tick the swimming part
// checks the body against the scene, the electric link solves the body (unless it touches
// something), the control link turns the currents into the next gait command, and the swimming
// part integrates to the next tick. `Simulator` runs it with local links (in process, the solve
// optionally pipelined in a worker thread); `efish serve swim` runs it with ZeroMQ links to the
// other two programs (efish/net). The physics is the same either way.
#pragma once

#include <functional>
#include <memory>
#include <optional>

#include "efish/sim/parts.h"

namespace efish::sim {

/// The electric part as the loop sees it.
class ElectricLink {
 public:
  virtual ~ElectricLink() = default;
  /// One tick: `body` is to be solved (every tick is: a run ends at a tick whose body cannot
  /// be). Returns the solve whose currents the controller gets at this tick (nothing: none yet,
  /// a pipelined link's first tick). `cores_free`: called, once, if this tick's solve goes on
  /// alone on the loop's thread (ElectricModel::Solve); a link whose solve runs elsewhere never
  /// calls it.
  virtual std::optional<ElectricSample> Exchange(const BodySample& body,
                                                 const CoresFree& cores_free) = 0;
  /// The run is over: wait for (and drop) a solve still under way.
  virtual void Finish() {}
  /// Wall time the loop spent waiting for a pipelined solve [s].
  virtual double wait_s() const { return 0.0; }
};

/// The sensorimotor part as the loop sees it.
class ControlLink {
 public:
  virtual ~ControlLink() = default;
  /// One tick: the body, the gait command the CPG follows, and this tick's solve (if any).
  virtual ControlReport Update(const BodySample& body, const control::GaitCommand& gait,
                               const ElectricSample* solved) = 0;
};

/// In-process links. Depth 0: the solve of a tick's body is used at that tick. Depth 1: it runs
/// in a worker thread while the dynamics integrate the next period, and its currents (with their
/// own time stamp) are used at the next tick.
std::unique_ptr<ElectricLink> LocalElectricLink(ElectricPart& part, int pipeline_depth);
std::unique_ptr<ControlLink> LocalControlLink(ControlPart& part);

/// What the loop reports after each tick.
struct TickInfo {
  BodySample body;
  double exchange_s = 0.0;  ///< wall time of the electric + control exchange
  double solve_s = 0.0;     ///< the solve's own wall time (0: none at this tick)
  bool more = false;        ///< another tick follows
};

struct LoopHooks {
  /// Before each tick (commands, pacing); false ends the run before the tick.
  std::function<bool()> before_tick;
  /// After each tick (statistics).
  std::function<void(const TickInfo&)> after_tick;
  /// After each tick, with its simulated time (progress lines).
  std::function<void(double t_s)> progress;
  /// After each tick, with the time series whose last row the tick recorded (the live viewer).
  std::function<void(const CsvTable& series)> recorded;
};

class CoupledLoop {
 public:
  /// `shadow`: a second SwimPart of the same scenario, or none. With one, each tick's period is
  /// integrated ahead in a worker thread, on the gait command the CPG already follows, from the
  /// moment the electric solve goes on alone (the link's cores_free) while it and the control
  /// finish; when the tick's command is that command to the last bit, the loop takes the
  /// shadow's motion instead of integrating the period again (the same code on the same state:
  /// the same numbers), otherwise it integrates the period itself.
  /// The shadow's worker runs in the background (where a core would idle) and the loop does not
  /// wait for it: a period not done by the time the command is known is integrated again by the
  /// loop. `wait_for_shadow` (tests: counts that do not depend on timing) waits for it instead.
  CoupledLoop(SwimPart& swim, ElectricLink& electric, ControlLink& control,
              SwimPart* shadow = nullptr, bool wait_for_shadow = false);
  ~CoupledLoop();

  /// Ticks until the swimming part ends the run (time limit, the head out of the tank, contact
  /// with contact: stop) or `before_tick` says stop. Exceptions of the links propagate; the
  /// result so far stays available.
  void Run(const LoopHooks& hooks = {});

  /// The run so far: the swimming part's result with the electric counters (the wall-clock
  /// fields are the caller's).
  SimulationResult Result() const;
  /// Periods integrated ahead by the shadow and taken (the others the loop integrated).
  long periods_ahead() const { return periods_ahead_; }

 private:
  class MotionAhead;
  SwimPart& swim_;
  ElectricLink& electric_;
  ControlLink& control_;
  std::unique_ptr<MotionAhead> ahead_;
  int solves_ = 0, elements_ = 0;
  long periods_ahead_ = 0;
  double electric_time_s_ = 0.0;
};

}  // namespace efish::sim
