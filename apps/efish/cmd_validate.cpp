#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <string>

#include "commands.h"
#include "efish/core/io.h"
#include "efish/model/amphibot.h"
#include "efish/validation/dynamics_checks.h"
#include "efish/validation/hydro_checks.h"
#include "plots.h"

namespace efish::cli {

namespace {

// A check that misses its bound: one line on stderr per check, exit status 2 (docs/errors.md).
void ReportFailures(const std::string& what, const std::vector<validation::Verdict>& verdicts) {
  const std::vector<std::string> failed = validation::Failures(verdicts);
  if (failed.empty()) return;
  std::fprintf(stderr, "efish: validate %s: %zu of %zu checks miss their bounds:\n", what.c_str(),
               failed.size(), verdicts.size());
  for (const std::string& f : failed) std::fprintf(stderr, "  %s\n", f.c_str());
  ExitStatus() = 2;
}

}  // namespace

void AddValidate(CLI::App& app) {
  struct Args {
    std::string what, out = "out/validate";
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "validate",
      "Verification report of a model: dynamics (multibody checks) or hydro (fluid "
      "checks, Lighthill's thrust, free-swimming speed curves); exits 2 naming the checks that "
      "miss their bounds");
  cmd->add_option("what", args->what, "Which model: dynamics, hydro")
      ->required()
      ->check(CLI::IsMember({"dynamics", "hydro"}));
  cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
  cmd->callback([args] {
    const std::filesystem::path out(args->out);
    if (args->what == "hydro") {
      const validation::HydroReport r = validation::CheckHydro();
      WriteJson(out / "hydro_validation.json", validation::ToJson(r));
      WriteFileAtomic(out / "hydro_validation.md", validation::ToMarkdown(r));
      RunPlotScript("plot_hydro.py",
                    {(out / "hydro_validation.json").string(), (out / "hydro_speed.png").string()});
      std::printf("hydro validation: paper gait %.4f m/s (%.3f BL/s); report in %s\n",
                  r.paper_gait.speed_m_s, r.paper_gait.speed_bl_s,
                  (out / "hydro_validation.md").c_str());
      ReportFailures("hydro", validation::Verdicts(r));
      return;
    }
    std::mt19937 rng(3);
    const std::vector<validation::DynamicsReport> reports = {
        validation::CheckDynamics("amphibot", model::AmphiBotChain(model::RobotGeometry{}, 1000.0),
                                  true),
        validation::CheckDynamics("random10", validation::RandomChain(10, rng), false)};
    nlohmann::json j = nlohmann::json::array();
    for (const auto& r : reports) j.push_back(validation::ToJson(r));
    WriteJson(out / "dynamics_validation.json", {{"reports", j}});
    WriteFileAtomic(out / "dynamics_validation.md", validation::ToMarkdown(reports));
    std::printf("dynamics validation: report in %s\n", (out / "dynamics_validation.md").c_str());
    std::vector<validation::Verdict> all;
    for (const auto& r : reports) {
      for (auto& v : validation::Verdicts(r)) all.push_back(std::move(v));
    }
    ReportFailures("dynamics", all);
  });
}

}  // namespace efish::cli
