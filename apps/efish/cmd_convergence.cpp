#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/validation/convergence_report.h"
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
      "Convergence report of a solver against analytic solutions (bem: 2-D, bem3d: 3-D); bem "
      "also measures the production mesh's error on the object signals dI/I; exits 2 naming "
      "each case or check that misses");
  cmd->add_option("what", args->what,
                  "Which study: bem (2-D) or bem3d (3-D: spheres, a spheroid, manufactured "
                  "solutions on the robot and a column in a box tank)")
      ->required()
      ->check(CLI::IsMember({"bem", "bem3d"}));
  cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
  cmd->add_flag("--quick", args->quick, "Fewer refinement levels (a smoke run)");
  cmd->add_flag("--no-plot", args->no_plot, "Do not draw the PNG");
  cmd->callback([args] {
    const validation::ConvergenceReport report =
        validation::RunConvergenceReport(args->what, args->quick);
    const std::filesystem::path out(args->out);
    const std::string& stem = report.stem;
    WriteJson(out / (stem + ".json"), report.json);
    WriteFileAtomic(out / (stem + ".md"), report.markdown);
    const std::vector<validation::CaseStudy>& cases = report.cases;
    const int failed = report.failed;
    std::printf("%s convergence: %zu studies, %d below their expected order; report in %s\n",
                args->what.c_str(), cases.size(), failed, (out / (stem + ".md")).c_str());
    if (!args->no_plot)
      RunPlotScript("plot_convergence.py",
                    {(out / (stem + ".json")).string(), (out / (stem + ".png")).string()});
    for (const std::string& miss : validation::Failures(report.verdicts)) {
      std::fprintf(stderr, "efish: convergence %s: %s\n", args->what.c_str(), miss.c_str());
      ExitStatus() = 2;
    }
    if (failed > 0) {
      for (const validation::CaseStudy& c : cases) {
        if (!c.Passed())
          std::fprintf(stderr,
                       "efish: convergence %s: %s: observed order %.2f on the %s, expected %.1f "
                       "(needs > %.1f)\n",
                       args->what.c_str(), c.name.c_str(), c.order_fitted, c.order_quantity.c_str(),
                       c.expected_order, c.expected_order - 0.1);
      }
      ExitStatus() = 2;
    }
  });
}

}  // namespace efish::cli
