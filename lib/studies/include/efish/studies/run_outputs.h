// One scenario run and the files it leaves (docs/simulator.md, outputs): timeseries.csv,
// summary.json, scene.json, scenario.resolved.yaml and, for a table built for the run,
// free_space.csv.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "efish/bem/mesh.h"
#include "efish/electric/electric_model.h"
#include "efish/scenario/scenario.h"
#include "efish/sim/parts.h"
#include "efish/sim/simulator.h"

namespace efish::studies {

/// The scene's outlines as JSON (`scene.json`, read by the figure scripts).
nlohmann::json SceneJson(const std::vector<electric::SceneOutline>& outlines);
/// The polygons of a 2-D BEM mesh's boundaries (the robot's too, if it holds it).
nlohmann::json SceneJson(const bem::Mesh& mesh);

/// The robot's outline (RobotOutline) at the time series' rows `every_s` apart from the first:
/// [{t_s, heading_deg, vertices_m}] (scene.json's `robot_outlines`, drawn by the trajectory
/// figure). Empty for a series without the pose and joint columns.
nlohmann::json RobotOutlinesJson(const scenario::Scenario& s, const CsvTable& series,
                                 double every_s);

/// A run's summary.json: the scenario's name, its electric model (`model`: 2d | 3d) and
/// pipeline depth, how it ended, times, counts, rates, and `extra`.
nlohmann::json RunSummaryJson(const scenario::Scenario& s, const sim::SimulationResult& r,
                              const nlohmann::json& extra);

/// What a finished 3-D run adds to its summary: the currents' error estimate at the start pose
/// (`current_error_estimate_relative` and `_elements`, as `efish currents` gives them: a second
/// solve at a coarser mesh). Empty for the 2-D model.
nlohmann::json CurrentsErrorEstimateJson(const scenario::Scenario& s);

/// Writes a run's outputs into `out` (`extra` entries are added to summary.json) and prints its
/// one-line summary.
void WriteRunOutputs(const scenario::Scenario& s, const std::filesystem::path& out,
                     const sim::SimulationResult& r, const nlohmann::json& extra);

/// Throws InputError when `input` (the scenario file) is one of the files a run writes into
/// `out` (e.g. `efish run DIR/scenario.resolved.yaml --out DIR`): the run would destroy it.
void CheckRunFolderKeepsInput(const std::filesystem::path& input, const std::filesystem::path& out);

/// Runs one scenario with a progress line and writes its outputs into `out`. The folder is made
/// (and checked writable) first and cleared of the files a run owns. SIGINT / SIGTERM stop the
/// run at the next tick: the outputs so far are written (end_reason "interrupted (SIGINT)") and
/// Interrupted is thrown (efish/core/stop_signals.h). `recorded`: after each tick, with the series
/// so far (the live viewer).
sim::SimulationResult RunScenario(const scenario::Scenario& s, const std::filesystem::path& out,
                                  const sim::RowCallback& recorded = {});

}  // namespace efish::studies
