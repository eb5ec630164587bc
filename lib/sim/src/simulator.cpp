#include "efish/sim/simulator.h"

#include <chrono>
#include <optional>

#include "efish/core/threads.h"
#include "efish/sim/coupled_loop.h"

namespace efish::sim {

struct Simulator::Impl {
  Impl(const scenario::Scenario& sc, const std::string& free_space_out)
      : scenario(sc), swim(sc), electric(sc), control(sc, free_space_out) {}
  scenario::Scenario scenario;
  SwimPart swim;
  ElectricPart electric;
  ControlPart control;
  std::optional<SwimPart> shadow;  // the motion ahead's, made at the first run that uses it
};

Simulator::Simulator(const scenario::Scenario& scenario, const std::string& free_space_out)
    : impl_(std::make_unique<Impl>(scenario, free_space_out)) {}

Simulator::~Simulator() = default;

SimulationResult Simulator::Run(const ProgressCallback& progress, const std::function<bool()>& stop,
                                const RowCallback& recorded) {
  Impl& m = *impl_;
  const auto wall0 = std::chrono::steady_clock::now();
  m.swim.Reset();
  m.control.Reset();
  const auto electric = LocalElectricLink(m.electric, m.scenario.electric.pipeline_depth);
  const auto control = LocalControlLink(m.control);
  // With a second core and the solve in the loop's thread, the periods are integrated ahead
  // beside the solve's serial part (CoupledLoop); not inside a study's parallel runs, whose
  // threads fill the cores, nor beside a pipelined solve, which has the second core.
  const bool ahead = m.scenario.electric.pipeline_depth == 0 && AssemblyThreads() > 1;
  if (ahead && !m.shadow) m.shadow.emplace(m.scenario);
  CoupledLoop loop(m.swim, *electric, *control, ahead ? &*m.shadow : nullptr);
  LoopHooks hooks;
  hooks.progress = progress;
  hooks.recorded = recorded;
  bool stopped = false;
  if (stop) hooks.before_tick = [&] { return !(stopped = stop()); };
  loop.Run(hooks);
  SimulationResult res = loop.Result();
  if (stopped) res.end_reason = "interrupted";
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.realtime_factor = res.wall_time_s > 0 ? res.sim_time_s / res.wall_time_s : 0.0;
  return res;
}

}  // namespace efish::sim
