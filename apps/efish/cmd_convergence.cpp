#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/validation/bem3d_convergence.h"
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
  auto* cmd = app.add_subcommand(
      "convergence",
      "Convergence report of a solver against analytic solutions (bem: 2-D, bem3d: 3-D)");
  cmd->add_option("what", args->what,
                  "Which study: bem (2-D) or bem3d (3-D: spheres, a spheroid, manufactured "
                  "solutions on the robot and a column in a box tank)")
      ->required()
      ->check(CLI::IsMember({"bem", "bem3d"}));
  cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
  cmd->add_flag("--quick", args->quick, "Fewer refinement levels (a smoke run)");
  cmd->add_flag("--no-plot", args->no_plot, "Do not draw the PNG");
  cmd->callback([args] {
    const bool three_d = args->what == "bem3d";
    std::vector<validation::CaseStudy> cases;
    if (three_d) {
      validation::Bem3dConvergenceOptions options;
      if (args->quick) {
        options.rings = {6, 12, 24};
        options.scales = {1.0, 0.7071067811865476};
      }
      cases = validation::RunBem3dConvergence(options);
    } else {
      validation::BemConvergenceOptions options;
      if (args->quick) {
        options.levels_constant = {16, 32, 64};
        options.levels_quadratic = {8, 16, 32};
        options.levels_robot = {16, 32, 64};
      }
      cases = validation::RunBemConvergence(options);
    }
    const std::filesystem::path out(args->out);
    const std::string stem = three_d ? "bem3d_convergence" : "bem_convergence";
    WriteJson(out / (stem + ".json"), validation::ToJson(cases));
    WriteFileAtomic(
        out / (stem + ".md"),
        three_d ? validation::ToMarkdown(
                      cases, "3-D BEM convergence report",
                      "`n` = latitude rings from pole to pole (spheres, spheroid) or triangles "
                      "(manufactured cases, "
                      "element sizes x 1, 2/3, 1/2)",
                      "In 3-D the order is fitted on the case's current (a "
                      "capacitance-type quantity) or, without one, on its potential. "
                      "The pointwise errors of the others are listed with them: the "
                      "flux's largest error over the triangles, found next to the "
                      "poles, and the manufactured cases' pointwise potential converge more "
                      "slowly (docs/bem3d.md).")
                : validation::ToMarkdown(cases));
    int failed = 0;
    for (const auto& c : cases) failed += c.Passed() ? 0 : 1;
    std::printf("%s convergence: %zu studies, %d below their expected order; report in %s\n",
                args->what.c_str(), cases.size(), failed, (out / (stem + ".md")).c_str());
    if (!args->no_plot)
      RunPlotScript("plot_convergence.py",
                    {(out / (stem + ".json")).string(), (out / (stem + ".png")).string()});
    if (failed > 0) ExitStatus() = 2;
  });
}

}  // namespace efish::cli
