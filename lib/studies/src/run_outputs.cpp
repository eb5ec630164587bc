#include "efish/studies/run_outputs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/core/progress.h"
#include "efish/core/stop_signals.h"
#include "efish/core/version.h"
#include "efish/electric/meshing.h"
#include "efish/scenario/mapping.h"
#include "efish/sim/simulator.h"
#include "efish/studies/currents.h"

namespace efish::studies {

nlohmann::json SceneJson(const bem::Mesh& mesh) {
  std::vector<electric::SceneOutline> outlines;
  for (int b = 0; b < static_cast<int>(mesh.boundaries.size()); ++b)
    outlines.push_back(
        {mesh.boundaries[b].name, mesh.boundaries[b].outer, mesh.BoundaryVertices(b)});
  return SceneJson(outlines);
}

nlohmann::json SceneJson(const std::vector<electric::SceneOutline>& outlines) {
  nlohmann::json scene;
  scene["boundaries"] = nlohmann::json::array();
  for (const electric::SceneOutline& o : outlines) {
    nlohmann::json v = nlohmann::json::array();
    for (const Vec2& p : o.vertices_m) v.push_back({p.x(), p.y()});
    scene["boundaries"].push_back({{"name", o.name}, {"tank", o.tank}, {"vertices_m", v}});
  }
  return scene;
}

nlohmann::json RobotOutlinesJson(const scenario::Scenario& s, const CsvTable& series,
                                 double every_s) {
  nlohmann::json out = nlohmann::json::array();
  const auto& cols = series.columns();
  auto index = [&](const char* name) {
    return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
  };
  const std::size_t x = index("x_m"), y = index("y_m"), h = index("heading_deg"),
                    q1 = index("q1_deg"), q2 = index("q2_deg");
  if (q2 >= cols.size() || series.rows() == 0) return out;
  const model::RobotGeometry g = scenario::RobotGeometryOf(s);
  double next = 0.0;
  for (std::size_t r = 0; r < series.rows(); ++r) {
    const double t = series.at(r, 0);
    if (t + 1e-9 < next) continue;
    next = t + every_s;
    const double deg = M_PI / 180.0;
    const TaggedPolygon p =
        model::RobotOutline(g, {Vec2(series.at(r, x), series.at(r, y)), series.at(r, h) * deg},
                            {series.at(r, q1) * deg, series.at(r, q2) * deg});
    nlohmann::json v = nlohmann::json::array();
    for (const Vec2& q : p.vertices) v.push_back({q.x(), q.y()});
    out.push_back({{"t_s", t}, {"heading_deg", series.at(r, h)}, {"vertices_m", v}});
  }
  return out;
}

namespace {

// The files a run owns in its folder (the figures are plot_run.py's): a reused folder is cleared
// of them first, so that no stale file of an earlier run stays beside the new ones.
constexpr std::initializer_list<const char*> kRunFiles = {
    "timeseries.csv", "summary.json",   "scene.json",  "scenario.resolved.yaml",
    "free_space.csv", "trajectory.png", "currents.png"};

// Finds an unwritable folder before the run, not after it; removes a previous run's files.
void PrepareRunFolder(const std::filesystem::path& out) {
  PrepareOutputFolder(out, kRunFiles);
}

}  // namespace

void CheckRunFolderKeepsInput(const std::filesystem::path& input,
                              const std::filesystem::path& out) {
  std::error_code ec;
  for (const char* f : kRunFiles) {
    if (std::filesystem::equivalent(input, out / f, ec))
      throw InputError("--out " + out.string() + ": holds the input " + input.string() +
                       ", which the run would overwrite: write to another folder");
  }
}

sim::SimulationResult RunScenario(const scenario::Scenario& s, const std::filesystem::path& out,
                                  const sim::RowCallback& recorded) {
  PrepareRunFolder(out);
  const StopSignals signals;  // Ctrl-C / SIGTERM: stop at the next tick, write what was computed
  sim::Simulator sim(s, (out / "free_space.csv").string());
  Progress progress("efish run " + s.name, s.simulation.duration_s);
  sim::SimulationResult r = sim.Run([&](double t) { progress.Update(t); },
                                    [] { return StopSignals::Caught() != 0; }, recorded);
  progress.Finish();
  const int signal = StopSignals::Caught();
  if (signal) {
    r.end_reason = std::string("interrupted (") + StopSignals::Name(signal) + ")";
    r.exploration.safe_explore = false;  // the criterion asks for the whole duration
  }
  WriteRunOutputs(s, out, r, signal ? nlohmann::json::object() : CurrentsErrorEstimateJson(s));
  if (signal)
    throw Interrupted(signal, std::string("interrupted by ") + StopSignals::Name(signal) +
                                  " after " + std::to_string(r.sim_time_s) +
                                  " s simulated; the outputs so far are in " + out.string());
  return r;
}

void WriteRunOutputs(const scenario::Scenario& s, const std::filesystem::path& out,
                     const sim::SimulationResult& r, const nlohmann::json& extra) {
  r.series.Save(out / "timeseries.csv");
  WriteFileAtomic(out / "scenario.resolved.yaml", scenario::ScenarioToYaml(s));
  // The scene's polygons, for the figures, as the scenario's electric model draws them, and the
  // robot's outline once a simulated second (the trajectory figure draws some of them).
  nlohmann::json scene = SceneJson(scenario::ElectricModelOf(s, /*dense=*/true)->Outlines());
  scene["robot_outlines"] = RobotOutlinesJson(s, r.series, 1.0);
  WriteJson(out / "scene.json", scene);
  WriteJson(out / "summary.json", RunSummaryJson(s, r, extra));
  std::printf(
      "%s: %s after %.2f s simulated (%.1f s wall, %.2fx real time, %d elements); outputs in %s\n",
      s.name.c_str(), r.end_reason.c_str(), r.sim_time_s, r.wall_time_s, r.realtime_factor,
      r.elements, out.c_str());
  std::fflush(stdout);
}

nlohmann::json CurrentsErrorEstimateJson(const scenario::Scenario& s) {
  nlohmann::json j = nlohmann::json::object();
  if (s.electric.model != scenario::ElectricModelKind::k3d) return j;
  const nlohmann::json c = SolveCurrents(s, s.name).report;
  for (const char* key : {"current_error_estimate_relative", "current_error_estimate_elements"})
    j[key] = c.at(key);
  return j;
}

nlohmann::json RunSummaryJson(const scenario::Scenario& s, const sim::SimulationResult& r,
                              const nlohmann::json& extra) {
  nlohmann::json j = {
      {"efish_version", Version()},
      {"scenario", s.name},
      {"model", ToString(s.electric.model)},
      {"pipeline_depth", s.electric.pipeline_depth},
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
      {"contact_times_s", r.contact_times_s},
      {"crossing_ticks", r.crossing_ticks},
      {"min_clearance_m",
       std::isnan(r.min_clearance_m) ? nlohmann::json(nullptr) : nlohmann::json(r.min_clearance_m)},
      {"contact", s.simulation.contact == scenario::ContactMode::kSlide ? "slide" : "stop"},
      {"first_contact_s",
       std::isnan(r.first_contact_s) ? nlohmann::json(nullptr) : nlohmann::json(r.first_contact_s)},
      {"electric_rate_hz", s.electric.rate_hz},
      {"dt_s", s.simulation.dt_s}};
  // Exploring safely (docs/simulator.md): distinct contacts, the tank's free cells visited.
  const sim::Exploration& e = r.exploration;
  j["contacts"] = e.contacts;
  j["path_length_m"] = e.path_length_m;
  j["coverage"] = e.coverage ? nlohmann::json(*e.coverage) : nlohmann::json(nullptr);
  j["safe_explore"] = e.safe_explore;
  j["safe_explore_coverage"] = sim::kSafeExploreCoverage;
  j.update(extra);
  return j;
}

}  // namespace efish::studies
