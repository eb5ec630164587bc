#include "efish/studies/paper.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <thread>

#include "efish/config/schema.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/core/statistics.h"
#include "efish/electric/free_space.h"
#include "efish/scenario/mapping.h"
#include "efish/studies/field_map.h"
#include "efish/studies/run_outputs.h"
#include "efish/studies/sweep.h"

namespace efish::studies {

namespace {

// runs.yaml: the closed-loop runs, each a base scenario plus overrides.
struct PaperRun {
  std::string name;
  std::vector<std::string> set;
  template <class V>
  void Visit(V& v) {
    v("name", name, schema::Any().Required());
    v("set", set);
  }
};
struct PaperRuns {
  int schema_version = 1;
  std::string base;
  std::vector<PaperRun> runs;
  template <class V>
  void Visit(V& v) {
    v("schema_version", schema_version, schema::Range(1, 1).Required());
    v("base", base, schema::Any().Required());
    v("runs", runs);
  }
};

PaperRuns LoadRuns(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "runs.yaml";
  YAML::Node root;
  try {
    root = YAML::Load(ReadTextFile(path));
  } catch (const YAML::ParserException& e) {
    throw InputError(path.string() + ":" + std::to_string(e.mark.line + 1) +
                     ": not valid YAML: " + e.msg);
  }
  PaperRuns runs;
  schema::Reader reader(root, "", path.string());
  runs.Visit(reader);
  reader.Finish();
  return runs;
}

// The overrides that make run `name` of runs.yaml from its base: the run's own, its name, then
// `overrides`.
std::vector<std::string> PaperRunOverrides(const PaperRuns& runs, const std::filesystem::path& dir,
                                           const std::string& name,
                                           const std::vector<std::string>& overrides) {
  for (const PaperRun& run : runs.runs) {
    if (run.name != name) continue;
    std::vector<std::string> set = run.set;
    set.push_back("name=" + run.name);
    set.insert(set.end(), overrides.begin(), overrides.end());
    return set;
  }
  throw InputError((dir / "runs.yaml").string() + ": runs: no run named '" + name + "'");
}

}  // namespace

scenario::Scenario LoadPaperRun(const std::filesystem::path& dir, const std::string& name,
                                const std::vector<std::string>& overrides) {
  const PaperRuns runs = LoadRuns(dir);
  return scenario::LoadScenario(dir / runs.base, PaperRunOverrides(runs, dir, name, overrides));
}

std::vector<std::string> PaperRunNames(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const PaperRun& run : LoadRuns(dir).runs) names.push_back(run.name);
  return names;
}

namespace {

// Fig. 8: phi and E on a grid around object A with the robot passing it.
void FieldAroundA(const scenario::Scenario& straight, const std::filesystem::path& out) {
  scenario::Scenario s = straight;
  // The nose just past A (on the robot's right), as the robot swims by it.
  const Vec2 a = straight.objects.empty() ? Vec2(0, -0.1) : straight.objects[0].center_m.xy;
  s.robot.start.position_m = Vec2(a.x() + 0.06, 0.0);
  // The scenario's electric model (2-D: its dense solve), the field in the plane of the robot's
  // axis (2-D: the swimming plane).
  const std::unique_ptr<electric::ElectricModel> model =
      scenario::ElectricModelOf(s, /*dense=*/true);
  const electric::RobotPose pose{Pose2{s.robot.start.position_m, 0.0}, {0, 0}};
  model->Check(pose);
  model->Solve(pose);
  const int n = 101;
  FieldOnGrid(*model, {a.x() - 0.25, 0.5, n}, {a.y() - 0.2, 0.4, n},
              scenario::FieldPlaneHeightOf(s))
      .Save(out / "field" / "field.csv");
  WriteJson(out / "field" / "scene.json", SceneJson(model->LastOutlines()));
}

// Robustness study: random start poses in the tank, with and without the object or in other
// scenes, closed loop.

// The overrides that put the tank and objects of a scene (a scenario file, loaded and so
// validated whole) in a survival run: its resolved tank and objects written back as flow YAML,
// every default visible.
std::vector<std::string> SceneOverrides(const scenario::Scenario& scene) {
  const YAML::Node resolved = YAML::Load(scenario::ScenarioToYaml(scene));
  return {"tank=" + schema::EmitFlowYaml(resolved["tank"]),
          "objects=" + schema::EmitFlowYaml(resolved["objects"])};
}

}  // namespace

nlohmann::json RunSurvival(const SurvivalOptions& options, const std::filesystem::path& out) {
  const std::filesystem::path& dir = options.dir;
  const int runs = options.runs;
  const double duration = options.duration_s;
  const unsigned seed = options.seed;
  const std::string& condition = options.condition;
  const std::vector<std::string>& overrides = options.overrides;
  if (condition != "empty" && condition != "object" && condition != "both" && condition != "none")
    throw InputError("survival: --condition must be empty, object, both or none, got '" +
                     condition + "'");
  // A condition: the paper's run it starts from, and the overrides that make its scene.
  struct Condition {
    std::string name, paper_run;
    std::vector<std::string> scene;
  };
  std::vector<Condition> conditions;
  for (const char* kind : {"empty", "object"}) {
    if (condition == "both" || condition == kind)
      conditions.push_back({kind, std::string("fig16_") + kind + "_1", {}});
  }
  for (const std::filesystem::path& path : options.scenes) {
    const scenario::Scenario scene = scenario::LoadScenario(path);
    Condition c{scene.name, "fig16_empty_1", SceneOverrides(scene)};
    for (const char* key : {"conditions", "duration_s", "seed", "safe_explore_coverage",
                            "coverage_cell_m", "runs", "scenes"}) {  // survival.json's own keys
      if (c.name == key)
        throw InputError(path.string() + ": name: '" + c.name +
                         "' is a key of survival.json; a scene needs another name");
    }
    for (const Condition& other : conditions) {
      if (other.name == c.name)
        throw InputError(path.string() + ": name: the survival study has a condition named '" +
                         c.name + "' already (a scene is named by its `name`)");
    }
    conditions.push_back(std::move(c));
  }
  if (conditions.empty())
    throw InputError("survival: no condition to run (--condition none and no --scene)");
  struct Job {
    std::string kind;  // its condition's name
    int condition;     // in `conditions`
    int index;
    scenario::Scenario scenario;
  };
  // Each run is the paper's run fig16_<kind>_1 (its base and overrides), then its scene's
  // overrides, then the options' overrides, then its duration, start pose and name: a point of
  // a sweep.
  const PaperRuns paper_runs = LoadRuns(dir);
  SweepPlan plan;
  plan.source = "survival study";
  plan.base = dir / paper_runs.base;
  plan.kind = "random";
  plan.parameters = {"robot.start.position_m", "robot.start.heading_deg"};
  plan.keep_path = true;
  // Solid walls and objects (simulation.contact: slide): a touch is counted and the run goes on,
  // its currents solved at every tick; `--set simulation.contact=stop` gives the paper's runs,
  // which end at the first touch (no contact forces: a body across a boundary has no electric
  // solution).
  auto run_overrides = [&](const Condition& c) {
    std::vector<std::string> set = c.scene;
    set.push_back("simulation.contact=slide");
    set.insert(set.end(), overrides.begin(), overrides.end());
    return set;
  };
  std::vector<Job> jobs;
  constexpr double kStartClearance = 0.15;  // [m]
  constexpr int kStartDraws = 1000;
  std::uniform_real_distribution<double> ux(-0.55, 0.6), uy(-0.45, 0.45), uh(-180.0, 180.0);
  for (int ci = 0; ci < static_cast<int>(conditions.size()); ++ci) {
    const Condition& c = conditions[ci];
    // The same draws for every condition; a draw its scene refuses is drawn again, so two
    // conditions start from the same poses only where their scenes refuse the same draws.
    std::mt19937 same(seed);
    for (int i = 0; i < runs; ++i) {
      scenario::Scenario s = LoadPaperRun(dir, c.paper_run, run_overrides(c));
      if (i == 0) scenario::CheckModelKeys(s, "survival: " + c.name);
      s.simulation.duration_s = duration;
      bool placed = false;
      for (int attempt = 0; attempt < kStartDraws && !placed; ++attempt) {
        s.robot.start.position_m = Vec2(ux(same), uy(same));
        s.robot.start.heading_deg = uh(same);
        try {  // a start pose must fit in the tank, clear of the object
          const electric::ElectricMeshing m = scenario::MeshingOf(s);
          const bem::Mesh scene = electric::BuildSceneMesh(scenario::SceneOf(s), m);
          const Pose2 pose{s.robot.start.position_m, DegToRad(s.robot.start.heading_deg)};
          const model::RobotGeometry geometry = scenario::RobotGeometryOf(s);
          electric::ValidateElectricScene(scene,
                                          electric::BuildRobotMesh(geometry, pose, {0, 0}, m));
          // ... with room to sense before touching: the body at least kStartClearance from
          // every wall and object (the mean currents need a period to build up).
          const std::vector<Vec2> outline = model::RobotOutline(geometry, pose, {0, 0}).vertices;
          double clearance = 1e9;
          for (int b = 0; b < static_cast<int>(scene.boundaries.size()); ++b) {
            const std::vector<Vec2> poly = scene.BoundaryVertices(b);
            for (const Vec2& p : outline)
              clearance = std::min(clearance, DistanceToPolygon(p, poly));
          }
          placed = clearance >= kStartClearance;
        } catch (const InputError&) {
        }
      }
      if (!placed)
        throw InputError("survival: " + c.name + ": no start pose in " +
                         std::to_string(kStartDraws) + " draws (x in [-0.55, 0.6] m, y in " +
                         "[-0.45, 0.45] m, any heading) leaves the whole body " +
                         std::to_string(kStartClearance).substr(0, 4) +
                         " m clear of every wall and object");
      s.name = "survival_" + c.name + "_" + std::to_string(i);
      jobs.push_back({c.name, ci, i, s});
    }
  }
  for (const Job& job : jobs) {
    const scenario::Scenario& js = job.scenario;
    SweepPoint p;
    p.index = static_cast<int>(plan.points.size());
    const Condition& c = conditions[job.condition];
    p.overrides = PaperRunOverrides(paper_runs, dir, c.paper_run, run_overrides(c));
    const std::string position = "[" + SweepNumber(js.robot.start.position_m.x()) + ", " +
                                 SweepNumber(js.robot.start.position_m.y()) + "]";
    const std::string heading = SweepNumber(js.robot.start.heading_deg);
    p.overrides.insert(
        p.overrides.end(),
        {"simulation.duration_s=" + SweepNumber(duration), "robot.start.position_m=" + position,
         "robot.start.heading_deg=" + heading, "name=" + js.name});
    p.values = {position, heading};
    plan.points.push_back(std::move(p));
  }
  // The runs spread over the cores, kept in out/survival_runs/ as they finish (an interrupted
  // study resumes there).
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  RunSweep(plan, out / "survival_runs", ThreadExecutor(cores), {false, true});
  const std::vector<nlohmann::ordered_json> rows = SweepRows(out / "survival_runs");
  std::vector<nlohmann::json> results(jobs.size());
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    const nlohmann::ordered_json& row = rows[k];
    if (row["status"] != "ok")
      throw InputError("survival: " + jobs[k].kind + " run " + std::to_string(jobs[k].index) +
                       ": " + row["error"].get<std::string>());
    results[k] = {{"kind", jobs[k].kind},
                  {"run", jobs[k].index},
                  {"start_m",
                   {jobs[k].scenario.robot.start.position_m.x(),
                    jobs[k].scenario.robot.start.position_m.y()}},
                  {"heading_deg", jobs[k].scenario.robot.start.heading_deg},
                  {"end_reason", row["end_reason"]},
                  {"sim_time_s", row["sim_time_s"]},
                  {"contact_s", row["contact_s"]},
                  {"first_contact_s", row["first_contact_s"]},
                  {"contacts", row["contacts"]},
                  {"coverage", row["coverage"]},
                  {"path_length_m", row["path_length_m"]},
                  {"safe_explore", row["safe_explore"]},
                  {"path_m", row.contains("nose_path_m") ? nlohmann::json(row["nose_path_m"])
                                                         : nlohmann::json::array()},
                  {"contact_points_m", row.contains("contact_points_m")
                                           ? nlohmann::json(row["contact_points_m"])
                                           : nlohmann::json::array()}};
    // How far the nose got from its start: a robot that only circles survives too (a law whose
    // curvature sits at its clamp turns in a ~0.5 m circle), and this tells it apart.
    double reach = 0.0;
    for (const auto& q : results[k]["path_m"]) {
      reach = std::max(reach,
                       std::hypot(q[0].get<double>() - results[k]["path_m"][0][0].get<double>(),
                                  q[1].get<double>() - results[k]["path_m"][0][1].get<double>()));
    }
    results[k]["reach_m"] = reach;
    std::printf("[survival] %s run %d: %s after %.1f s\n", jobs[k].kind.c_str(), jobs[k].index,
                row["end_reason"].get<std::string>().c_str(), row["sim_time_s"].get<double>());
  }
  std::fflush(stdout);
  nlohmann::json summary, scenes;
  for (const Job& job : jobs) {  // the tank (and object) of each condition, for the figure
    if (!scenes.contains(job.kind)) {
      scenes[job.kind] =
          SceneJson(scenario::ElectricModelOf(job.scenario, /*dense=*/true)->Outlines());
    }
  }
  nlohmann::json names = nlohmann::json::array();
  for (const Condition& c : conditions) {
    const char* kind = c.name.c_str();
    names.push_back(c.name);
    int survived = 0, untouched = 0, safe = 0, n = 0;
    double t_sum = 0, contact_sum = 0, reach_sum = 0, coverage_sum = 0, contacts_sum = 0;
    for (const auto& r : results) {
      if (r["kind"] != kind) continue;
      ++n;
      reach_sum += r["reach_m"].get<double>();
      survived += r["end_reason"] == "time limit" ? 1 : 0;
      untouched += r["end_reason"] == "time limit" && r["first_contact_s"].is_null() ? 1 : 0;
      t_sum += r["sim_time_s"].get<double>();
      contact_sum += r["contact_s"].get<double>();
      contacts_sum += r["contacts"].get<double>();
      coverage_sum += r["coverage"].is_null() ? 0.0 : r["coverage"].get<double>();
      safe += r["safe_explore"].get<bool>() ? 1 : 0;
    }
    // The paper's criterion: a run ends when the head leaves the tank (or, here, enters the
    // object). The stricter one: the body never touched anything.
    const Interval ci = n ? WilsonInterval(survived, n) : Interval{0.0, 1.0};
    // And the one that cannot be met by circling: no contact and kSafeExploreCoverage of the
    // tank visited (docs/simulator.md, "Exploring safely").
    const Interval safe_ci = n ? WilsonInterval(safe, n) : Interval{0.0, 1.0};
    summary[kind] = {{"runs", n},
                     {"survived", survived},
                     {"survived_fraction", n ? double(survived) / n : 0.0},
                     {"survived_ci95", {ci.lo, ci.hi}},
                     {"untouched_fraction", n ? double(untouched) / n : 0.0},
                     {"mean_time_s", n ? t_sum / n : 0.0},
                     {"mean_contact_s", n ? contact_sum / n : 0.0},
                     {"mean_reach_m", n ? reach_sum / n : 0.0},
                     {"safe_explore", safe},
                     {"safe_explore_fraction", n ? double(safe) / n : 0.0},
                     {"safe_explore_ci95", {safe_ci.lo, safe_ci.hi}},
                     {"mean_contacts", n ? contacts_sum / n : 0.0},
                     {"mean_coverage", n ? coverage_sum / n : 0.0}};
    std::printf(
        "[survival] %s: %d of %d runs kept the head in the tank %g s (%.0f %%, Wilson 95 %% "
        "interval %.0f-%.0f %%), mean time %.1f s; %d of %d never touched a wall or an object, "
        "mean contact time %.1f s; the nose got %.2f m from its start on average; safe "
        "exploration (no contact, >= %.0f %% of the tank covered) %d of %d (Wilson 95 %% "
        "interval %.0f-%.0f %%), mean coverage %.1f %%\n",
        kind, survived, n, duration, n ? 100.0 * survived / n : 0.0, 100 * ci.lo, 100 * ci.hi,
        n ? t_sum / n : 0.0, untouched, n, n ? contact_sum / n : 0.0, n ? reach_sum / n : 0.0,
        100 * sim::kSafeExploreCoverage, safe, n, 100 * safe_ci.lo, 100 * safe_ci.hi,
        n ? 100 * coverage_sum / n : 0.0);
  }
  summary["conditions"] = names;
  summary["duration_s"] = duration;
  summary["seed"] = seed;
  summary["safe_explore_coverage"] = sim::kSafeExploreCoverage;
  if (!jobs.empty())  // the coverage grid's cell: the robot's width
    summary["coverage_cell_m"] = scenario::RobotGeometryOf(jobs.front().scenario).width_m;
  summary["runs"] = results;
  summary["scenes"] = scenes;
  WriteJson(out / "survival.json", summary);
  return summary;
}

namespace {

// The open-loop scenarios of `dir` (straight, corner_turn): each with `overrides`, then a
// reference run's own (`reference`: no objects, no tank), last, so that a user's `objects=` or
// `tank.` override never puts them back into the run the drops are measured against.
struct OpenLoopRuns {
  std::filesystem::path dir;
  std::vector<std::string> overrides;
  scenario::Scenario Load(const std::string& name,
                          const std::vector<std::string>& reference = {}) const {
    std::vector<std::string> set = overrides;
    set.insert(set.end(), reference.begin(), reference.end());
    const std::filesystem::path path = dir / (name + ".yaml");
    scenario::Scenario s = scenario::LoadScenario(path, set);
    scenario::CheckModelKeys(s, path.string());  // each run solves with one model, as efish run's
    return s;
  }
  // Every run of Straight() and Corner(), loaded (and so checked) before the first one starts.
  void CheckAll() const {
    Load("straight");
    Load("straight", {"objects=[]"});
    Load("corner_turn");
    Load("corner_turn", {"tank.shape=none"});
  }
  // Figs. 7, 9: the straight swim past A and B, and the same swim without objects.
  void Straight(const std::filesystem::path& out, const std::string& tag) const {
    std::printf("[%s] fig. 7, 9: straight swim past A and B, and the same swim without objects\n",
                tag.c_str());
    RunScenario(Load("straight"), out / "straight");
    RunScenario(Load("straight", {"objects=[]", "name=straight_free"}), out / "straight_free");
  }
  // Figs. 10, 11, 13: the preset corner turn, and the same turn in unbounded water (what the
  // curvature alone does to the currents).
  void Corner(const std::filesystem::path& out, const std::string& tag) const {
    std::printf("[%s] fig. 10, 11, 13: preset corner turn\n", tag.c_str());
    RunScenario(Load("corner_turn"), out / "corner_turn");
    RunScenario(Load("corner_turn", {"tank.shape=none", "name=corner_turn_free"}),
                out / "corner_turn_free");
  }
};

}  // namespace

void RunPaper(const PaperOptions& options, const std::filesystem::path& out) {
  const std::filesystem::path& dir = options.dir;
  const OpenLoopRuns runs{dir, options.overrides};
  // Every run's scenario is loaded and checked before the first run starts (an override that
  // one of them refuses stops the study before anything is written).
  runs.CheckAll();
  std::vector<std::string> closed_loop = {"corner_avoidance"};
  if (!options.quick) {
    for (const char* kind : {"empty", "object"})
      for (int i = 1; i <= 5; ++i)
        closed_loop.push_back(std::string("fig16_") + kind + "_" + std::to_string(i));
  }
  for (const std::string& name : closed_loop) {
    scenario::CheckModelKeys(LoadPaperRun(dir, name, options.overrides),
                             (dir / "runs.yaml").string() + ": " + name);
  }
  runs.Straight(out, "paper");
  std::printf("[paper] fig. 8: field around A\n");
  const scenario::Scenario straight = runs.Load("straight");
  FieldAroundA(straight, out);
  runs.Corner(out, "paper");
  std::printf("[paper] fig. 12: free-space table\n");
  electric::FreeSpaceOptions fo = scenario::FreeSpaceOptionsOf(straight);
  for (int k = -6; k <= 6; ++k) fo.alphas_deg.push_back(5.0 * k);
  const model::RobotGeometry geometry = scenario::RobotGeometryOf(straight);
  electric::BuildFreeSpaceTable(geometry, fo)
      .Save(out / "free_space.csv",
            "fig. 12 free-space table\n" + electric::FreeSpaceRecipe(geometry, fo));
  std::printf("[paper] fig. 14, 15: closed-loop corner avoidance\n");
  RunScenario(LoadPaperRun(dir, "corner_avoidance", options.overrides), out / "corner_avoidance");
  for (const std::string& name : closed_loop) {
    if (name == "corner_avoidance") continue;
    std::printf("[paper] fig. 16: %s\n", name.c_str());
    RunScenario(LoadPaperRun(dir, name, options.overrides), out / name);
  }
}

void RunModels(const ModelsOptions& options, const std::filesystem::path& out) {
  for (const auto* list : {&options.overrides, &options.overrides_2d, &options.overrides_3d})
    for (const std::string& kv : *list)
      if (kv.rfind("electric.model=", 0) == 0)
        throw InputError("models: " + kv +
                         ": electric.model is the study's own (2d, then 3d), not an override");
  std::vector<std::pair<std::string, OpenLoopRuns>> models;
  for (const std::string model : {"2d", "3d"}) {
    std::vector<std::string> set = options.overrides;
    set.push_back("electric.model=" + model);
    const std::vector<std::string>& own =
        model == "2d" ? options.overrides_2d : options.overrides_3d;
    set.insert(set.end(), own.begin(), own.end());
    models.emplace_back(model, OpenLoopRuns{options.dir, set});
  }
  // Every scenario of both models is loaded (and so checked) before the first run starts: a key
  // the 3-D model refuses stops the study before the 2-D runs, not after them.
  for (const auto& [model, runs] : models) runs.CheckAll();
  for (const auto& [model, runs] : models) {
    const std::string tag = "models, " + model;
    runs.Straight(out / model, tag);
    runs.Corner(out / model, tag);
  }
}

}  // namespace efish::studies
