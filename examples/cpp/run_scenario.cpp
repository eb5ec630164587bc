// A scenario run from C++: load a scenario file (or the built-in defaults), override keys as
// `efish run --set` does, run the coupled simulator, read the time series.
#include <cstdio>
#include <exception>

#include "efish/core/error.h"
#include "efish/scenario/scenario.h"
#include "efish/sim/simulator.h"

int main(int argc, char** argv) {
  using namespace efish;
  try {
    const std::vector<std::string> overrides = {"simulation.duration_s=2", "name=example"};
    const scenario::Scenario s =
        argc > 1 ? scenario::LoadScenario(argv[1], overrides)
                 : scenario::ParseScenario("schema_version: 1\n", "(defaults)", overrides);
    sim::Simulator simulator(s);
    const sim::SimulationResult r = simulator.Run();
    std::printf("%s: %s after %.2f s, %d electric solves of %d elements, %zu rows\n",
                s.name.c_str(), r.end_reason.c_str(), r.sim_time_s, r.electric_solves, r.elements,
                r.series.rows());
    return r.series.rows() > 0 ? 0 : 1;
  } catch (const InputError& e) {
    std::fprintf(stderr, "run_scenario: %s\n", e.what());
    return 1;
  }
}
