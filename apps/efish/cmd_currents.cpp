#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "commands.h"
#include "efish/bem/solver.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/sim/electric_scene.h"

namespace efish::cli {

namespace {

struct Axis {
  double lo, hi;
  int n;
};

// "x0:x1:nx,y0:y1:ny"
std::pair<Axis, Axis> ParseGrid(const std::string& text) {
  Axis ax[2];
  std::istringstream in(text);
  std::string part;
  int k = 0;
  while (std::getline(in, part, ',')) {
    if (k >= 2) break;
    double lo, hi;
    int n;
    char c1, c2;
    std::istringstream p(part);
    if (!(p >> lo >> c1 >> hi >> c2 >> n) || c1 != ':' || c2 != ':' || !(hi > lo) || n < 2 ||
        n > 2000 || !p.eof()) {
      throw InputError("--field " + text +
                       ": expected x0:x1:nx,y0:y1:ny with x1 > x0, 2 <= n <= 2000");
    }
    ax[k++] = {lo, hi, n};
  }
  if (k != 2 || in.rdbuf()->in_avail() > 0) {
    throw InputError("--field " + text + ": expected x0:x1:nx,y0:y1:ny");
  }
  return {ax[0], ax[1]};
}

}  // namespace

void AddCurrents(CLI::App& app) {
  struct Args {
    std::string scenario, field, out = "out/currents";
    std::vector<std::string> overrides;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "currents",
      "Solve the electric problem of a scenario (robot at its start pose and joint "
      "angles, tank, objects, free-standing electrodes); print the currents as JSON");
  cmd->add_option("scenario", args->scenario, "Scenario file (YAML)")->required();
  cmd->add_option("--set", args->overrides, "Override a scenario key: key.path=value (repeatable)");
  cmd->add_option("--field", args->field,
                  "Also write phi and E on a grid x0:x1:nx,y0:y1:ny [m] to OUT/field.csv");
  cmd->add_option("--out", args->out, "Output folder for --field")->capture_default_str();
  cmd->callback([args] {
    const Scenario s = LoadScenario(args->scenario, args->overrides);
    std::pair<Axis, Axis> grid;
    if (!args->field.empty()) grid = ParseGrid(args->field);  // fail before solving
    ElectricMeshing meshing = MeshingOf(s);
    bem::Mesh scene = BuildSceneMesh(s, meshing);
    bem::Mesh robot;
    if (s.robot.present) {
      const Pose2 nose{s.robot.start.position_m, DegToRad(s.robot.start.heading_deg)};
      robot = BuildRobotMesh(RobotGeometryOf(s), nose,
                             {DegToRad(s.robot.joints_deg[0]), DegToRad(s.robot.joints_deg[1])},
                             meshing);
    }
    ValidateElectricScene(scene, robot);
    bem::Mesh all = scene;
    bem::Append(all, robot);
    bool any_electrode = false;
    for (const auto& e : all.elements) any_electrode |= e.bc.electrode >= 0;
    if (!any_electrode)
      throw InputError(args->scenario + ": no electrode (no robot, no electric.electrodes)");
    const bem::Solution sol = bem::SolveDense(all);
    const double gamma = s.water.conductivity_S_m, eta = s.electric.eta_m;
    const auto I = bem::ElectrodeCurrents(all, sol, gamma, eta);
    nlohmann::json j;
    j["currents_A"] = nlohmann::json::object();
    double largest = 0.0;
    const int robot_electrodes = s.robot.present ? 5 : 0;
    for (std::size_t i = 0; i < I.size(); ++i) {
      const bool is_robot = static_cast<int>(i) < 5;
      if (is_robot && i >= static_cast<std::size_t>(robot_electrodes)) continue;
      const std::string name =
          is_robot ? ElectrodeName(static_cast<int>(i)) : s.electric.electrodes[i - 5].name;
      j["currents_A"][name] = I[i];
      largest = std::max(largest, std::abs(I[i]));
    }
    j["conservation_residual_A"] = bem::ConservationResidual(all, sol, gamma, eta);
    j["conservation_residual_relative"] =
        largest > 0 ? std::abs(j["conservation_residual_A"].get<double>()) / largest : 0.0;
    j["elements"] = all.size();
    j["eta_m"] = eta;
    j["conductivity_S_m"] = gamma;
    if (!args->field.empty()) {
      const auto [ax, ay] = grid;
      CsvTable t({"x_m", "y_m", "phi_V", "Ex_V_m", "Ey_V_m"});
      std::vector<std::array<double, 5>> rows(static_cast<std::size_t>(ax.n) * ay.n);
#pragma omp parallel for schedule(dynamic, 16)
      for (int k = 0; k < ax.n * ay.n; ++k) {
        const int i = k % ax.n, jj = k / ax.n;
        const Vec2 x(ax.lo + (ax.hi - ax.lo) * i / (ax.n - 1),
                     ay.lo + (ay.hi - ay.lo) * jj / (ay.n - 1));
        const bem::FieldSample f = bem::EvaluateField(all, sol, x);
        rows[k] = {x.x(), x.y(), f.phi, f.e.x(), f.e.y()};
      }
      for (const auto& r : rows) t.AddRow({r.begin(), r.end()});
      const std::filesystem::path out(args->out);
      t.Save(out / "field.csv");
      WriteJson(out / "currents.json", j);
      j["field_csv"] = (out / "field.csv").string();
    }
    std::printf("%s\n", j.dump(2).c_str());
  });
}

}  // namespace efish::cli
