#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "commands.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/electric/meshing.h"
#include "efish/scenario/mapping.h"
#include "efish/studies/currents.h"
#include "efish/studies/field_map.h"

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
    double field_z = std::nan("");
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
  auto* field_z = cmd->add_option(
      "--field-z", args->field_z,
      "3-D: height of the field's horizontal plane above the floor [m] (default: the robot's "
      "axis)");
  cmd->callback([args, field_z] {
    const scenario::Scenario s = scenario::LoadScenario(args->scenario, args->overrides);
    scenario::CheckStartBody(s, args->scenario);
    scenario::CheckModelKeys(s, args->scenario);
    std::pair<Axis, Axis> grid;
    if (!args->field.empty()) grid = ParseGrid(args->field);  // fail before solving
    if (field_z->count() > 0 && s.electric.model != scenario::ElectricModelKind::k3d)
      throw InputError("--field-z: needs electric.model 3d (the 2-D field has no height)");
    if (field_z->count() > 0) {
      const bool in_water = s.electric.model == scenario::ElectricModelKind::k3d &&
                            args->field_z > 0.0 && args->field_z < s.tank.depth_m;
      if (!in_water) {
        throw InputError("--field-z " + std::to_string(args->field_z) +
                         ": expected a height inside the water, 0 < z < tank.depth_m (" +
                         std::to_string(s.tank.depth_m) + " m), with electric.model 3d");
      }
    }
    studies::CurrentsSolve solve =
        studies::SolveCurrents(s, args->scenario, [](const std::string& line) {
          std::fprintf(stderr, "efish currents: %s\n", line.c_str());
        });
    const electric::ElectricModel* model = solve.model.get();
    nlohmann::json& j = solve.report;
    if (!args->field.empty()) {
      const auto [ax, ay] = grid;
      const double z = scenario::FieldPlaneHeightOf(s, args->field_z);
      const CsvTable t = studies::FieldOnGrid(*model, {ax.lo, ax.hi - ax.lo, ax.n},
                                              {ay.lo, ay.hi - ay.lo, ay.n}, z);
      const std::filesystem::path out(args->out);
      t.Save(out / "field.csv");
      WriteJson(out / "currents.json", j);
      j["field_csv"] = (out / "field.csv").string();
    }
    std::printf("%s\n", j.dump(2).c_str());
  });
}

}  // namespace efish::cli
