#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/validation/bem_convergence.h"
#include "plots.h"

namespace efish::cli {

void AddConvergence(CLI::App& app) {
  struct Args {
    std::string what;
    std::string out = "out/convergence";
    bool quick = false;
    bool no_plot = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("convergence",
                                 "Convergence report of a solver against analytic solutions (bem)");
  cmd->add_option("what", args->what, "Which study: bem")
      ->required()
      ->check(CLI::IsMember({"bem"}));
  cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
  cmd->add_flag("--quick", args->quick, "Fewer refinement levels (a smoke run)");
  cmd->add_flag("--no-plot", args->no_plot, "Do not draw the PNG");
  cmd->callback([args] {
    validation::BemConvergenceOptions options;
    if (args->quick) {
      options.levels_constant = {16, 32, 64};
      options.levels_quadratic = {8, 16, 32};
      options.levels_robot = {16, 32, 64};
    }
    const auto cases = validation::RunBemConvergence(options);
    const std::filesystem::path out(args->out);
    WriteJson(out / "bem_convergence.json", validation::ToJson(cases));
    WriteFileAtomic(out / "bem_convergence.md", validation::ToMarkdown(cases));
    int failed = 0;
    for (const auto& c : cases) failed += c.Passed() ? 0 : 1;
    std::printf("bem convergence: %zu studies, %d below their expected order; report in %s\n",
                cases.size(), failed, (out / "bem_convergence.md").c_str());
    if (!args->no_plot)
      RunPlotScript("plot_convergence.py", {(out / "bem_convergence.json").string(),
                                            (out / "bem_convergence.png").string()});
  });
}

}  // namespace efish::cli
