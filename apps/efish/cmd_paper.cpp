#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "efish/core/error.h"
#include "efish/studies/paper.h"
#include "efish/studies/paper_report.h"
#include "plots.h"

namespace efish::cli {

void AddPaper(CLI::App& app) {
  struct Args {
    std::string out = "out/paper", dir = DataDir("EFISH_PAPER_DIR", "paper", EFISH_PAPER_DIR);
    bool quick = false, report_only = false;
    std::string study;
    int runs = 20;
    unsigned seed = 2011;
    double duration = 120.0;
    std::string condition = "both";
    std::vector<std::string> overrides, scenes, overrides_2d, overrides_3d;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("paper",
                                 "Reproduce the paper's studies (figs. 7-16): run the scenarios of "
                                 "paper/, draw the figures, write report.md / report.json");
  cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
  cmd->add_option("--scenarios", args->dir, "Folder of the paper's scenario files")
      ->capture_default_str();
  cmd->add_flag("--quick", args->quick, "Skip the ten fig. 16 runs (the slowest part)");
  auto* report_only = cmd->add_flag(
      "--report-only", args->report_only,
      "Run nothing: measure the report and draw the figures of the runs already in --out");
  cmd->add_option("--study", args->study,
                  "Run one study instead: survival (random starts, closed loop) or models (the "
                  "open-loop runs of figs. 7-13 on the 2-D and the 3-D model, side by side)")
      ->check(CLI::IsMember({"survival", "models"}));
  cmd->add_option("--seed", args->seed, "survival: seed of the random start poses")
      ->capture_default_str();
  cmd->add_option("--runs", args->runs, "survival: start poses per condition (1 to 10000)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  report_only->excludes(
      cmd->add_option("--set", args->overrides,
                      "Override a scenario key of every run, e.g. electric.model=3d (repeatable)"));
  cmd->add_option("--duration", args->duration, "survival: seconds per run (0.05 to 36000)")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 36000.0));
  cmd->add_option("--condition", args->condition,
                  "survival: the tank without the object, with it, both, or none (only the "
                  "--scene conditions)")
      ->capture_default_str()
      ->check(CLI::IsMember({"empty", "object", "both", "none"}));
  cmd->add_option("--scene", args->scenes,
                  "survival: a scenario file whose tank and objects make one more condition, "
                  "named by its `name` (repeatable), e.g. scenarios/three_objects.yaml")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set-2d", args->overrides_2d,
                  "models: override a key of the 2-D runs only (repeatable)");
  cmd->add_option("--set-3d", args->overrides_3d,
                  "models: override a key of the 3-D runs only, e.g. "
                  "electric.mesh_3d.accuracy=0.02 (repeatable)");
  cmd->callback([args, cmd] {
    const std::filesystem::path out(args->out), dir(args->dir);
    // An option of another study is refused, never ignored.
    const auto given = [cmd](const char* name) { return cmd->count(name) > 0; };
    for (const char* name : {"--seed", "--runs", "--duration", "--condition"})
      if (given(name) && args->study != "survival")
        throw InputError(std::string("paper: ") + name + " is an option of --study survival");
    if (given("--quick") && !args->study.empty())
      throw InputError("paper: --quick is an option of the paper's sequence, not of --study " +
                       args->study);
    if (args->study != "survival" && !args->scenes.empty())
      throw InputError("paper: --scene is an option of --study survival");
    if (args->study != "models" && !(args->overrides_2d.empty() && args->overrides_3d.empty()))
      throw InputError("paper: --set-2d and --set-3d are options of --study models");
    if (args->study == "models") {
      if (args->report_only && !(args->overrides_2d.empty() && args->overrides_3d.empty()))
        throw InputError("paper: --report-only runs nothing: --set-2d and --set-3d do not apply");
      if (!args->report_only)
        studies::RunModels({dir, args->overrides, args->overrides_2d, args->overrides_3d}, out);
      studies::WriteModelsReport(out);
      if (RunPlotScript("plot_models.py", {out.string()}))
        std::printf("[models] figures: %s\n", (out / "models_fig09.png").c_str());
      std::printf("[models] report: %s\n", (out / "models.md").c_str());
      return;
    }
    if (args->study == "survival") {
      studies::RunSurvival({dir,
                            args->runs,
                            args->duration,
                            args->seed,
                            args->condition,
                            {args->scenes.begin(), args->scenes.end()},
                            args->overrides},
                           out);
      if (RunPlotScript("plot_survival.py", {(out / "survival.json").string()}))
        std::printf("[survival] figure: %s\n", (out / "survival.png").c_str());
      return;
    }
    if (!args->report_only) studies::RunPaper({dir, args->quick, args->overrides}, out);
    studies::WritePaperReport(out, studies::MeasurePaperReport(out));
    RunPlotScript("paper_figures.py", {out.string()});
    std::printf("[paper] figures and report in %s\n", out.c_str());
  });
}

}  // namespace efish::cli
