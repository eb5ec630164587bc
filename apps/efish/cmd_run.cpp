#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "efish/sim/scenario.h"

namespace efish::cli {

void NotAvailable(const std::string& name, const std::string& why) {
  std::fprintf(stderr, "efish %s: not available yet (%s)\n", name.c_str(), why.c_str());
  ExitStatus() = kNotAvailable;
}

void AddRun(CLI::App& app) {
  struct Args {
    std::string scenario;
    std::string out = "out/run";
    std::vector<std::string> overrides;
    bool check_only = false;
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
  cmd->callback([args] {
    const Scenario s = LoadScenario(args->scenario, args->overrides);
    if (args->check_only) {
      std::fputs(ScenarioToYaml(s).c_str(), stdout);
      return;
    }
    NotAvailable("run", "the coupled simulator lands with issue 7; '" + args->scenario +
                            "' is valid (see --check)");
  });
}

void AddPlaceholders(CLI::App& app) {
  struct Entry {
    const char* name;
    const char* help;
    const char* issue;
  };
  static const Entry entries[] = {
      {"paper", "Reproduce the paper's figures", "issue 7"},
      {"calibrate", "Fit eta (and sensor parameters) to measured currents", "issue 9"},
      {"serve", "Run a networked service (swim, electric, control, all)", "issue 8"},
  };
  for (const auto& e : entries) {
    auto* cmd = app.add_subcommand(e.name, e.help);
    cmd->allow_extras();
    const std::string name = e.name, issue = e.issue;
    cmd->callback([name, issue] { NotAvailable(name, "lands with " + issue); });
  }
}

}  // namespace efish::cli
