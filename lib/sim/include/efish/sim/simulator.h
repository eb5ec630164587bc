// The coupled simulator (paper section III; docs/simulator.md): dynamics + hydrodynamics at the
// dynamics step (RK4), CPG + PD at the same step, the electric solve (BEM step solver) at the
// electric rate, the period-mean / correction / avoidance pipeline at the electric rate.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "efish/core/io.h"
#include "efish/sim/scenario.h"

namespace efish {

struct SimulationResult {
  std::string end_reason;  ///< "time limit", "left the tank", "contact with <body>"
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double realtime_factor = 0.0;  ///< simulated seconds per wall second
  double mean_speed_m_s = 0.0;   ///< path length of the nose / time (sampled at the electric rate)
  int electric_solves = 0;
  int elements = 0;              ///< largest BEM mesh of the run
  double electric_time_s = 0.0;  ///< wall time spent in the electric solves
  double electric_wait_s = 0.0;  ///< pipelined: wall time the loop waited for the solver
  CsvTable series{{"t_s"}};      ///< the time series (units in the column names)
};

/// Called after each electric update with the simulated time (for progress lines).
using ProgressCallback = std::function<void(double t_s)>;

class Simulator {
 public:
  /// Builds every component from the scenario (throws InputError for bad scenarios, e.g. the
  /// robot outside the tank). `free_space_out`: where to save a table built for the run (empty:
  /// not saved).
  explicit Simulator(const Scenario& scenario, const std::string& free_space_out = "");
  ~Simulator();

  SimulationResult Run(const ProgressCallback& progress = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace efish
