#include "efish/validation/convergence_report.h"

#include "efish/core/error.h"
#include "efish/validation/bem3d_convergence.h"
#include "efish/validation/production_mesh.h"

namespace efish::validation {

ConvergenceReport RunConvergenceReport(const std::string& what, bool quick) {
  if (what != "bem" && what != "bem3d")
    throw InputError("convergence: '" + what + "': expected bem or bem3d");
  const bool three_d = what == "bem3d";
  ConvergenceReport report;
  report.stem = three_d ? "bem3d_convergence" : "bem_convergence";
  if (three_d) {
    Bem3dConvergenceOptions options;
    if (quick) {
      options.rings = {6, 12, 24};
      options.scales = {1.0, 0.7071067811865476};
    }
    report.cases = RunBem3dConvergence(options);
    report.markdown =
        ToMarkdown(report.cases, "3-D BEM convergence report",
                   "`n` = latitude rings from pole to pole (spheres, spheroid) or triangles "
                   "(manufactured cases, "
                   "element sizes x 1, 2/3, 1/2)",
                   "In 3-D the order is fitted on the case's current (a "
                   "capacitance-type quantity) or, without one, on its potential. "
                   "The pointwise errors of the others are listed with them: the "
                   "flux's largest error over the triangles, found next to the "
                   "poles, and the manufactured cases' pointwise potential converge more "
                   "slowly (docs/bem3d.md).");
  } else {
    BemConvergenceOptions options;
    if (quick) {
      options.levels_constant = {16, 32, 64};
      options.levels_quadratic = {8, 16, 32};
      options.levels_robot = {16, 32, 64};
    }
    report.cases = RunBemConvergence(options);
    report.markdown = ToMarkdown(report.cases);
  }
  report.json = ToJson(report.cases);
  if (!three_d) {
    const ProductionMeshStudy production = RunProductionMeshStudy(quick);
    report.json["production_mesh"] = ToJson(production);
    report.markdown += ToMarkdown(production);
    report.verdicts = Verdicts(production);
  }
  for (const auto& c : report.cases) report.failed += c.Passed() ? 0 : 1;
  return report;
}

}  // namespace efish::validation
