#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "efish/core/io.h"
#include "efish/studies/eta.h"
#include "plots.h"

namespace efish::cli {

void AddEta(CLI::App& app) {
  struct Args {
    std::string scenario, out = "out/eta";
    std::vector<std::string> overrides;
    bool study = false, quick = false, no_plot = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "eta",
      "Derive eta: solve the scenario's robot at its start pose with the 2-D model (currents per "
      "metre) and the 3-D model (amperes) and fit the length that maps one onto the other "
      "(docs/eta.md); writes OUT/eta.json and eta.md");
  cmd->add_option("scenario", args->scenario, "Scenario file (YAML)")->required();
  cmd->add_option("--set", args->overrides, "Override a scenario key: key.path=value (repeatable)");
  cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
  cmd->add_flag("--study", args->study,
                "Also the study: eta against water depth, height above the floor, joint angles "
                "and wall distance, and 2-D against 3-D relative current changes near objects "
                "and walls (OUT/eta_study.json, .md, .png)");
  cmd->add_flag("--quick", args->quick, "The study with two values per factor (a smoke run)");
  cmd->add_flag("--no-plot", args->no_plot, "Do not draw the study's PNG");
  cmd->callback([args] {
    const scenario::Scenario s = scenario::LoadScenario(args->scenario, args->overrides);
    const std::filesystem::path out(args->out);
    const studies::EtaFit fit = studies::MeasureEta(s);
    nlohmann::json j = studies::ToJson(fit);
    WriteJson(out / "eta.json", j);
    WriteFileAtomic(out / "eta.md", studies::ToMarkdown(fit, s.name));
    std::printf("%s\n", j.dump(2).c_str());
    if (!args->study) return;
    studies::EtaStudyOptions o;
    o.quick = args->quick;
    studies::RunEtaStudy(s, out, o);
    std::printf("eta study: %s\n", (out / "eta_study.md").c_str());
    if (!args->no_plot)
      RunPlotScript("plot_eta.py",
                    {(out / "eta_study.json").string(), (out / "eta_study.png").string()});
  });
}

}  // namespace efish::cli
