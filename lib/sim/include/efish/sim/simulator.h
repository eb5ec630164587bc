// The coupled simulator (paper section III; docs/simulator.md): dynamics + hydrodynamics at the
// dynamics step (RK4), CPG + PD at the same step, the electric solve (BEM step solver) at the
// electric rate, the period-mean / correction / avoidance pipeline at the electric rate.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "efish/core/io.h"
#include "efish/scenario/scenario.h"
#include "efish/sim/parts.h"

namespace efish::sim {

/// Called after each electric update with the simulated time (for progress lines).
using ProgressCallback = std::function<void(double t_s)>;
/// Called after each tick with the time series whose last row it recorded (the live viewer).
using RowCallback = std::function<void(const CsvTable& series)>;

class Simulator {
 public:
  /// Builds every component from the scenario (throws InputError for bad scenarios, e.g. the
  /// robot outside the tank). `free_space_out`: where to save a table built for the run (empty:
  /// not saved).
  explicit Simulator(const scenario::Scenario& scenario, const std::string& free_space_out = "");
  ~Simulator();

  /// Runs to the end, or until `stop` (asked before each tick) says so: then the result holds
  /// the ticks so far and end_reason "interrupted". `recorded`: after each tick.
  SimulationResult Run(const ProgressCallback& progress = {},
                       const std::function<bool()>& stop = {}, const RowCallback& recorded = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace efish::sim
