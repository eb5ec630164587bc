// Subcommands of the `efish` tool. Each Add* function registers one subcommand on the app; its
// callback throws efish::InputError for bad input (main prints it and exits 1) and returns the
// process exit status otherwise.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>

#include <nlohmann/json.hpp>

#include "efish/scenario/scenario.h"
#include "efish/sim/parts.h"
#include "efish/sim/simulator.h"

namespace efish::cli {

/// The exit status the selected subcommand asks for (set by its callback).
inline int& ExitStatus() {
  static int status = 0;
  return status;
}

void AddRun(CLI::App& app);
/// Runs one scenario into `out` (timeseries.csv, summary.json, scene.json, resolved scenario)
/// and draws its figures.
/// `recorded`: after each tick (the live viewer).
void RunScenario(const scenario::Scenario& s, const std::filesystem::path& out, bool plots,
                 const sim::RowCallback& recorded = {});
void AddConvergence(CLI::App& app);
void AddCurrents(CLI::App& app);
void AddEta(CLI::App& app);
void AddValidate(CLI::App& app);
void AddTable(CLI::App& app);
void AddCalibrate(CLI::App& app);
void AddPaper(CLI::App& app);
void AddServe(CLI::App& app);
void AddSweep(CLI::App& app);
void AddView(CLI::App& app);

}  // namespace efish::cli
