#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "commands.h"
#include "efish/core/error.h"
#include "efish/studies/sweep.h"
#include "mpi_sweep.h"
#include "plots.h"

namespace efish::cli {

void AddSweep(CLI::App& app) {
  struct Args {
    std::string sweep, out = "out/sweep";
    std::optional<int> jobs;  ///< absent: the cores
    bool fresh = false, no_plot = false, check_only = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "sweep",
      "Run a parameter sweep (a grid or random samples of scenario keys over a base scenario); "
      "one row per run in OUT/sweep.csv. Resumes an interrupted sweep from OUT. Under "
      "mpirun -n N the runs are spread over the ranks");
  cmd->add_option("sweep", args->sweep, "Sweep file (YAML, docs/sweep.md)")->required();
  cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
  cmd->add_option("--jobs", args->jobs,
                  "Runs at a time in this process (default: the cores; 1 per rank under MPI)");
  cmd->add_flag("--fresh", args->fresh, "Redo every run, ignoring the finished runs in OUT");
  cmd->add_flag("--no-plot", args->no_plot, "Do not draw sweep.png");
  cmd->add_flag("--check", args->check_only,
                "Only validate the sweep file (its keys, the base scenario with every swept key) "
                "and print the plan resolved: each run's overrides");
  cmd->callback([args] {
    if (args->jobs && (*args->jobs < 1 || *args->jobs > 1024))
      throw InputError("--jobs " + std::to_string(*args->jobs) + ": expected 1 to 1024");
    if (args->check_only) {
      std::fputs(studies::SweepPlanToYaml(studies::LoadSweep(args->sweep)).c_str(), stdout);
      return;
    }
    const std::filesystem::path out(args->out);
    const studies::SweepOptions options{args->fresh, true};
    auto plot = [&](const studies::SweepPlan& plan) {
      if (!args->no_plot && plan.parameters.size() <= 2)
        RunPlotScript("plot_sweep.py", {out.string()});
    };
    if (!LaunchedByMpi()) {
      const studies::SweepPlan plan = studies::LoadSweep(args->sweep);
      const int jobs = args->jobs
                           ? *args->jobs
                           : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
      const auto outcome = studies::RunSweep(plan, out, studies::ThreadExecutor(jobs), options);
      plot(plan);
      ExitStatus() = outcome.failed > 0 ? 4 : 0;
      return;
    }
    MpiSession mpi;
    studies::SweepPlan plan;
    try {  // every rank reads the file, so every rank fails alike on a bad one
      plan = studies::LoadSweep(args->sweep);
    } catch (const InputError&) {
      if (mpi.rank() == 0) throw;
      ExitStatus() = 1;
      return;
    }
    try {
      if (mpi.rank() != 0) {
        RunMpiWorker(mpi, plan);
        return;
      }
      const int jobs = args->jobs.value_or(1);
      if (jobs != 1)
        std::fprintf(stderr, "efish: --jobs %d ignored under MPI (one run per rank)\n", jobs);
      std::printf("[sweep] MPI: %d ranks\n", mpi.size());
      const auto outcome = studies::RunSweep(plan, out, MpiExecutor(mpi), options);
      plot(plan);
      ExitStatus() = outcome.failed > 0 ? 4 : 0;
    } catch (const std::exception& e) {  // the other ranks wait on this one: end them all
      std::fprintf(stderr, "efish: %s\n", e.what());
      std::fflush(stderr);
      mpi.Abort(1);
    }
  });
}

}  // namespace efish::cli
