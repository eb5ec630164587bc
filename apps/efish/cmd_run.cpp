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
#include "efish/sim/electric_scene.h"
#include "efish/sim/scenario.h"
#include "efish/sim/simulator.h"
#include "plots.h"

namespace efish::cli {

void AddRun(CLI::App& app) {
  struct Args {
    std::string scenario;
    std::string out = "out/run";
    std::vector<std::string> overrides;
    bool check_only = false;
    bool no_plot = false;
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
  cmd->callback([args] {
    const Scenario s = LoadScenario(args->scenario, args->overrides);
    if (args->check_only) {
      std::fputs(ScenarioToYaml(s).c_str(), stdout);
      return;
    }
    const std::filesystem::path out(args->out);
    RunScenario(s, out, !args->no_plot);
  });
}

nlohmann::json SceneJson(const bem::Mesh& mesh) {
  nlohmann::json scene;
  scene["boundaries"] = nlohmann::json::array();
  for (int b = 0; b < static_cast<int>(mesh.boundaries.size()); ++b) {
    nlohmann::json v = nlohmann::json::array();
    for (const Vec2& p : mesh.BoundaryVertices(b)) v.push_back({p.x(), p.y()});
    scene["boundaries"].push_back(
        {{"name", mesh.boundaries[b].name}, {"tank", mesh.boundaries[b].outer}, {"vertices_m", v}});
  }
  return scene;
}

void RunScenario(const Scenario& s, const std::filesystem::path& out, bool plots) {
  Simulator sim(s, (out / "free_space.csv").string());
  Progress progress("efish run " + s.name, s.simulation.duration_s);
  const SimulationResult r = sim.Run([&](double t) { progress.Update(t); });
  progress.Finish();
  WriteRunOutputs(s, out, r, {{"pipeline_depth", s.electric.pipeline_depth}}, plots);
}

void WriteRunOutputs(const Scenario& s, const std::filesystem::path& out, const SimulationResult& r,
                     const nlohmann::json& extra, bool plots) {
  r.series.Save(out / "timeseries.csv");
  WriteFileAtomic(out / "scenario.resolved.yaml", ScenarioToYaml(s));
  // The scene's polygons, for the figures.
  WriteJson(
      out / "scene.json",
      SceneJson(BuildSceneMesh(s, {s.electric.element_size_m, s.electric.robot_element_size_m})));
  nlohmann::json j = {
      {"efish_version", Version()},
      {"scenario", s.name},
      {"end_reason", r.end_reason},
      {"sim_time_s", r.sim_time_s},
      {"mean_speed_m_s", r.mean_speed_m_s},
      {"wall_time_s", r.wall_time_s},
      {"realtime_factor", r.realtime_factor},
      {"elements", r.elements},
      {"electric_solves", r.electric_solves},
      {"electric_time_s", r.electric_time_s},
      {"electric_wait_s", r.electric_wait_s},
      {"contact_ticks", r.contact_ticks},
      {"first_contact_s",
       std::isnan(r.first_contact_s) ? nlohmann::json(nullptr) : nlohmann::json(r.first_contact_s)},
      {"electric_rate_hz", s.electric.rate_hz},
      {"dt_s", s.simulation.dt_s}};
  j.update(extra);
  WriteJson(out / "summary.json", j);
  std::printf(
      "%s: %s after %.2f s simulated (%.1f s wall, %.2fx real time, %d elements); outputs in %s\n",
      s.name.c_str(), r.end_reason.c_str(), r.sim_time_s, r.wall_time_s, r.realtime_factor,
      r.elements, out.c_str());
  std::fflush(stdout);
  if (plots && r.series.rows() > 1) RunPlotScript("plot_run.py", {out.string()});
}

}  // namespace efish::cli
