// The paper's studies (docs/simulator.md): the sequence of runs behind figs. 7-16, and the
// survival study (closed loop from random start poses). The scenarios come from a folder
// (paper/): straight.yaml, corner_turn.yaml, and the closed-loop runs of `runs.yaml`, each the
// base scenario it names plus its own overrides.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "efish/scenario/scenario.h"

namespace efish::studies {

/// The closed-loop run `name` of `dir`/runs.yaml (corner_avoidance, fig16_empty_1, ...): its
/// base scenario with the run's overrides, then `overrides`.
scenario::Scenario LoadPaperRun(const std::filesystem::path& dir, const std::string& name,
                                const std::vector<std::string>& overrides = {});
/// The names of the runs in `dir`/runs.yaml, in order.
std::vector<std::string> PaperRunNames(const std::filesystem::path& dir);

struct PaperOptions {
  std::filesystem::path dir;  ///< the scenario folder
  bool quick = false;         ///< skip the fig. 16 runs
  /// Applied to every run after its own overrides (e.g. `electric.model=3d`).
  std::vector<std::string> overrides;
};

/// Runs the sequence into `out` (one folder per run, field/, free_space.csv); the figures and
/// the report are drawn from those files.
void RunPaper(const PaperOptions& options, const std::filesystem::path& out);

struct ModelsOptions {
  std::filesystem::path dir;           ///< the scenario folder (straight.yaml, corner_turn.yaml)
  std::vector<std::string> overrides;  ///< applied to every run
  /// Applied to the runs of one model only (a key of that model's mesh, say).
  std::vector<std::string> overrides_2d, overrides_3d;
};

/// The open-loop runs of figs. 7-13 (the straight swim and the preset corner turn, each with its
/// reference run: no objects, unbounded water) on the 2-D and on the 3-D model, into `out`/2d
/// and `out`/3d, the same folders as `RunPaper`'s.
void RunModels(const ModelsOptions& options, const std::filesystem::path& out);

struct SurvivalOptions {
  std::filesystem::path dir;  ///< the scenario folder (the runs fig16_empty_1, fig16_object_1)
  int runs = 20;              ///< start poses per condition
  double duration_s = 120.0;
  unsigned seed = 2011;            ///< of the start poses
  std::string condition = "both";  ///< empty | object | both | none
  /// Scenario files, each one more condition (named by its `name`): its tank and objects in
  /// place of the paper's, the rest of the run as the empty condition's.
  std::vector<std::filesystem::path> scenes;
  std::vector<std::string> overrides;  ///< applied to every run
};

/// Runs the study, writes `out`/survival.json and returns it.
nlohmann::json RunSurvival(const SurvivalOptions& options, const std::filesystem::path& out);

}  // namespace efish::studies
