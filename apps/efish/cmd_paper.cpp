#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "efish/bem/solver.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/core/version.h"
#include "efish/sim/electric_scene.h"
#include "efish/sim/free_space.h"
#include "plots.h"

namespace efish::cli {

namespace {

// Fig. 8: phi and E on a grid around object A with the robot passing it.
void FieldAroundA(const Scenario& straight, const std::filesystem::path& out) {
  Scenario s = straight;
  s.robot.start.position_m = Vec2(-0.02, 0.0);
  const ElectricMeshing meshing{s.electric.element_size_m, s.electric.robot_element_size_m};
  bem::Mesh mesh = BuildSceneMesh(s, meshing);
  const bem::Mesh robot =
      BuildRobotMesh(RobotGeometry{}, Pose2{s.robot.start.position_m, 0.0}, {0, 0}, meshing);
  ValidateElectricScene(mesh, robot);
  bem::Append(mesh, robot);
  const bem::Solution sol = bem::SolveDense(mesh);
  const int n = 101;
  std::vector<std::array<double, 5>> rows(n * n);
#pragma omp parallel for schedule(dynamic, 16)
  for (int k = 0; k < n * n; ++k) {
    const Vec2 x(-0.45 + 0.5 * (k % n) / (n - 1), -0.3 + 0.4 * (k / n) / (n - 1));
    const bem::FieldSample f = bem::EvaluateField(mesh, sol, x);
    rows[k] = {x.x(), x.y(), f.phi, f.e.x(), f.e.y()};
  }
  CsvTable t({"x_m", "y_m", "phi_V", "Ex_V_m", "Ey_V_m"});
  for (const auto& r : rows) t.AddRow({r.begin(), r.end()});
  t.Save(out / "field" / "field.csv");
  nlohmann::json scene;
  scene["boundaries"] = nlohmann::json::array();
  for (int b = 0; b < static_cast<int>(mesh.boundaries.size()); ++b) {
    nlohmann::json v = nlohmann::json::array();
    for (const Vec2& p : mesh.BoundaryVertices(b)) v.push_back({p.x(), p.y()});
    scene["boundaries"].push_back(
        {{"name", mesh.boundaries[b].name}, {"tank", mesh.boundaries[b].outer}, {"vertices_m", v}});
  }
  WriteJson(out / "field" / "scene.json", scene);
}

}  // namespace

void AddPaper(CLI::App& app) {
  struct Args {
    std::string out = "out/paper", dir = EFISH_PAPER_DIR;
    bool quick = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("paper",
                                 "Reproduce the paper's studies (figs. 7-16): run the scenarios of "
                                 "paper/, draw the figures, write report.md / report.json");
  cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
  cmd->add_option("--scenarios", args->dir, "Folder of the paper's scenario files")
      ->capture_default_str();
  cmd->add_flag("--quick", args->quick, "Skip the ten fig. 16 runs (the slowest part)");
  cmd->callback([args] {
    const std::filesystem::path out(args->out), dir(args->dir);
    auto load = [&](const std::string& name, const std::vector<std::string>& set = {}) {
      return LoadScenario(dir / (name + ".yaml"), set);
    };
    const Scenario straight = load("straight");
    std::printf(
        "[paper] fig. 7, 9: straight swim past A and B, and the same swim without objects\n");
    RunScenario(straight, out / "straight", false);
    RunScenario(load("straight", {"objects=[]", "name=straight_free"}), out / "straight_free",
                false);
    std::printf("[paper] fig. 8: field around A\n");
    FieldAroundA(straight, out);
    std::printf("[paper] fig. 10, 11, 13: preset corner turn\n");
    RunScenario(load("corner_turn"), out / "corner_turn", false);
    // The same preset turn in unbounded water: what the curvature alone does to the currents.
    RunScenario(load("corner_turn", {"tank.shape=none", "name=corner_turn_free"}), out / "corner_turn_free", false);
    std::printf("[paper] fig. 12: free-space table\n");
    FreeSpaceOptions fo;
    fo.gait = {DegToRad(straight.robot.gait.amplitude_deg), straight.robot.gait.frequency_hz,
               straight.robot.gait.wave_number, 0.0};
    for (int k = -6; k <= 6; ++k) fo.alphas_deg.push_back(5.0 * k);
    fo.meshing = {straight.electric.element_size_m, straight.electric.robot_element_size_m};
    BuildFreeSpaceTable(RobotGeometry{}, fo)
        .Save(out / "free_space.csv", "fig. 12 free-space table");
    std::printf("[paper] fig. 14, 15: closed-loop corner avoidance\n");
    RunScenario(load("corner_avoidance"), out / "corner_avoidance", false);
    if (!args->quick) {
      for (const char* kind : {"empty", "object"}) {
        for (int i = 1; i <= 5; ++i) {
          const std::string name = std::string("fig16_") + kind + "_" + std::to_string(i);
          std::printf("[paper] fig. 16: %s\n", name.c_str());
          RunScenario(load(name), out / name, false);
        }
      }
    }
    RunPlotScript("paper_figures.py", {out.string()});
    std::printf("[paper] figures and report in %s\n", out.c_str());
  });
}

}  // namespace efish::cli
