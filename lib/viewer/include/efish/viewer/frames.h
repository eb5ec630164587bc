// What the page of `efish view` draws (docs/viewer.md): a run's scene, the robot's outline at each
// tick (RobotOutline, the simulator's own), the contact marks and the traces, as JSON.
#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "efish/scenario/scenario.h"

namespace efish::viewer {

/// The time-series columns the page plots (besides t_s); a run's timeseries.csv has them all.
const std::vector<std::string>& TraceColumns();

/// A scenario's drawing: the static scene once, then one frame per time-series row.
class Frames {
 public:
  /// `columns`: the time series' header; InputError (naming `source`) when a column the page
  /// needs is missing.
  Frames(const scenario::Scenario& scenario, const std::vector<std::string>& columns,
         const std::string& source);
  /// The scene only (it builds the scenario's electric model to draw it: a live run makes it
  /// before its first tick); BindColumns before Outline, Uses or Traces.
  explicit Frames(const scenario::Scenario& scenario);
  void BindColumns(const std::vector<std::string>& columns, const std::string& source);
  ~Frames();
  Frames(Frames&&) noexcept;

  /// Name, electric model, the scene's outlines (as the model draws them), the 3-D extents
  /// (water depth, the robot's axis height and height, spheres), the electrodes, trace names.
  nlohmann::json Header() const;

  /// One row's frame: `t`, the trace values, the outline (flat x0, y0, x1, y1, ... [m], rounded
  /// to 0.1 mm), its segment tags (a string of digits: 0 skin, i electrode i), and `contact`
  /// (the outline across a shape, or, with contact: slide, within the contact skin of one).
  struct Frame {
    std::vector<double> outline;
    std::string tags;
    bool contact = false;
  };
  Frame Outline(std::span<const double> row) const;
  /// Whether the drawing reads time-series column `column` (those must be finite numbers).
  bool Uses(std::size_t column) const;
  /// The trace values of a row, in TraceColumns() order (t_s first).
  std::vector<double> Traces(std::span<const double> row) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A finished run's page data: Header() plus `summary` (summary.json), `t` and the traces as
/// columns, every tick's outline, tags and contact flag, and `field` (phi and |E| on a grid, from
/// `field_csv` when it is not empty). Reads `dir`'s summary.json, scenario.resolved.yaml,
/// timeseries.csv (and scene.json's presence); InputError naming the file and the rule.
nlohmann::json LoadRun(const std::filesystem::path& dir, const std::filesystem::path& field_csv);

/// A field map file (`efish currents --field`: x_m, y_m, phi_V, Ex_V_m, Ey_V_m on a grid) as
/// {nx, ny, x0, x1, y0, y1, phi, E}; InputError naming the file when it is not such a grid.
nlohmann::json LoadField(const std::filesystem::path& csv);

}  // namespace efish::viewer
