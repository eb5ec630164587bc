#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "commands.h"
#include "efish/core/error.h"
#include "efish/core/progress.h"
#include "efish/core/version.h"
#include "efish/electric/free_space.h"
#include "efish/scenario/mapping.h"

namespace efish::cli {

void AddTable(CLI::App& app) {
  struct Args {
    std::string what, out = "out/free_space.csv", scenario, alphas;
    int samples = 40;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "table",
      "Build the free-space correction table Ibar_inf(alpha) (paper fig. 12): the robot "
      "undulating with curvature alpha in unbounded water, currents averaged over a period, with "
      "the scenario's electric model (2-D or 3-D)");
  cmd->add_option("what", args->what, "Which table: free-space")
      ->required()
      ->check(CLI::IsMember({"free-space"}));
  cmd->add_option("--out", args->out, "Output CSV file")->capture_default_str();
  cmd->add_option(
      "--scenario", args->scenario,
      "Take the gait (A, nu, k), water conductivity and the electric model from a scenario "
      "(2-D: eta and the robot's mesh size; 3-D: electric.mesh_3d, its solver)");
  auto* alphas =
      cmd->add_option("--alphas", args->alphas,
                      "alpha grid in degrees: first:last:count (count 1-1000, |alpha| <= 90); "
                      "default -M:M:13 with M = max(30, the scenario's control.max_curvature_deg), "
                      "the grid a run builds");
  cmd->add_option("--samples", args->samples, "Samples per undulation period (even)")
      ->capture_default_str();
  cmd->callback([args, alphas] {
    if (alphas->count() > 0 && args->alphas.empty())
      throw InputError("--alphas: the value is empty (give first:last:count, or leave it out)");
    scenario::Scenario s = args->scenario.empty()
                               ? scenario::ParseScenario("schema_version: 1\n", "(defaults)")
                               : scenario::LoadScenario(args->scenario);
    electric::FreeSpaceOptions o = scenario::FreeSpaceOptionsOf(s);
    o.samples_per_period = args->samples;
    if (args->alphas.empty()) {  // what a run would build: it spans the commanded curvature
      const double m = std::max(30.0, s.control.avoidance.max_curvature_deg);
      std::ostringstream grid;
      grid << -m << ":" << m << ":13";
      args->alphas = grid.str();
    }
    double lo, hi;
    int n;
    char c1, c2;
    std::istringstream in(args->alphas);
    const std::string flag = "--alphas " + args->alphas + ": ";
    if (!(in >> lo >> c1 >> hi >> c2 >> n) || c1 != ':' || c2 != ':' || !(in >> std::ws).eof())
      throw InputError(flag + "expected first:last:count (degrees, degrees, a whole number)");
    if (n < 1 || n > 1000) throw InputError(flag + "the count must be a whole number in [1, 1000]");
    if (n > 1 && !(hi > lo)) throw InputError(flag + "last must exceed first when count > 1");
    if (!(std::abs(lo) <= 90 && std::abs(hi) <= 90))
      throw InputError(flag + "curvatures must lie in [-90, 90] degrees (the joints' range)");
    for (int k = 0; k < n; ++k) o.alphas_deg.push_back(n == 1 ? lo : lo + (hi - lo) * k / (n - 1));
    Progress progress("free-space table", 1.0);
    const model::RobotGeometry geometry = scenario::RobotGeometryOf(s);
    const auto table =
        electric::BuildFreeSpaceTable(geometry, o, [&](double f) { progress.Update(f); });
    progress.Finish();
    std::ostringstream comment;
    comment << "efish " << Version()
            << " free-space table: mean currents over one period, unbounded water\n"
            << "gait A = " << s.robot.gait.amplitude_deg << " deg, nu = " << o.gait.frequency_hz
            << " Hz, k = " << o.gait.wave_number << "; gamma = " << o.conductivity_S_m << " S/m; ";
    if (o.model_3d)
      comment << "the 3-D model (amperes, no eta; its mesh in the line below)";
    else
      comment << "the 2-D model, eta = " << o.eta_m << " m; robot elements "
              << o.meshing.robot_element_m << " m";
    comment << "; " << o.samples_per_period << " samples per period\n"
            << electric::FreeSpaceRecipe(geometry, o);
    table.Save(args->out, comment.str());
    std::printf("free-space table: %d alphas written to %s\n", n, args->out.c_str());
  });
}

}  // namespace efish::cli
