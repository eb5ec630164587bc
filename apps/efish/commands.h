// Subcommands of the `efish` tool. Each Add* function registers one subcommand on the app; its
// callback throws efish::InputError for bad input (main prints it and exits 1) and returns the
// process exit status otherwise.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>

#include <nlohmann/json.hpp>

#include "efish/bem/mesh.h"
#include "efish/sim/parts.h"
#include "efish/sim/scenario.h"

namespace efish::cli {

/// The exit status the selected subcommand asks for (set by its callback).
inline int& ExitStatus() {
  static int status = 0;
  return status;
}

void AddRun(CLI::App& app);
/// The polygons of a BEM mesh's boundaries as JSON (`scene.json`, read by the figure scripts).
nlohmann::json SceneJson(const bem::Mesh& mesh);

/// Runs one scenario into `out` (timeseries.csv, summary.json, scene.json, resolved scenario,
/// PNGs).
void RunScenario(const Scenario& s, const std::filesystem::path& out, bool plots);
/// Writes a run's outputs into `out`; `extra` entries are added to summary.json.
void WriteRunOutputs(const Scenario& s, const std::filesystem::path& out, const SimulationResult& r,
                     const nlohmann::json& extra, bool plots);
void AddConvergence(CLI::App& app);
void AddCurrents(CLI::App& app);
void AddValidate(CLI::App& app);
void AddTable(CLI::App& app);
void AddCalibrate(CLI::App& app);
void AddPaper(CLI::App& app);
void AddServe(CLI::App& app);

}  // namespace efish::cli
