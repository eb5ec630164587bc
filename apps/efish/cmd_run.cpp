#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/core/progress.h"
#include "efish/core/version.h"
#include "efish/scenario/scenario.h"
#include "efish/sim/parts.h"
#include "efish/studies/run_outputs.h"
#include "plots.h"
#include "view.h"

namespace efish::cli {

void AddRun(CLI::App& app) {
  struct Args {
    std::string scenario;
    std::string out = "out/run";
    std::vector<std::string> overrides;
    bool check_only = false;
    bool no_plot = false;
    bool view = false;
    int port = kDefaultViewPort;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("run",
                                 "Run a scenario: the coupled swimming + electric + control "
                                 "simulation; writes timeseries.csv, summary.json, plots");
  cmd->add_option("scenario", args->scenario, "Scenario file (YAML)")->required();
  cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
  cmd->add_option("--set", args->overrides, "Override a scenario key: key.path=value (repeatable)");
  cmd->add_flag("--check", args->check_only,
                "Only validate the scenario and print it resolved (all defaults visible)");
  cmd->add_flag("--no-plot", args->no_plot, "Do not draw the PNG figures");
  cmd->add_flag("--view", args->view,
                "Show the run live in the browser (prints the page's address; the run never "
                "waits for it; docs/viewer.md)");
  cmd->add_option("--port", args->port, "--view: port on 127.0.0.1 (0: any free port)")
      ->capture_default_str();
  cmd->callback([args] {
    const scenario::Scenario s = scenario::LoadScenario(args->scenario, args->overrides);
    if (!s.robot.present)
      throw InputError(args->scenario + ": robot.present: false: " + sim::kNoRobotToSwim);
    scenario::CheckStartBody(s, args->scenario);
    scenario::CheckModelKeys(s, args->scenario);
    studies::CheckRunFolderKeepsInput(args->scenario, args->out);
    // The electric model as the run builds it, with the file named (milliseconds: meshes only).
    sim::CheckElectricModelOf(s, args->scenario);
    if (args->check_only) {
      sim::LoadFreeSpaceTableOf(s);  // a table the run would refuse is refused here too
      std::fputs(scenario::ScenarioToYaml(s).c_str(), stdout);
      return;
    }
    const std::filesystem::path out(args->out);
    if (!args->view) {
      RunScenario(s, out, !args->no_plot);
      return;
    }
    LiveView view(s, args->port);
    try {
      RunScenario(s, out, !args->no_plot, view.Callback());
    } catch (...) {
      view.End(out / "summary.json");  // an interrupted run wrote its outputs so far
      throw;
    }
    view.End(out / "summary.json");
  });
}

void RunScenario(const scenario::Scenario& s, const std::filesystem::path& out, bool plots,
                 const sim::RowCallback& recorded) {
  const sim::SimulationResult r = studies::RunScenario(s, out, recorded);
  if (plots && r.series.rows() > 1) RunPlotScript("plot_run.py", {out.string()});
}

}  // namespace efish::cli
