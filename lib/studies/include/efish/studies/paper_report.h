// The paper's report (docs/simulator.md): the quantities of figs. 7-16 measured on the files a
// run of the paper's sequence left in a folder (each run's timeseries.csv, summary.json and
// scenario.resolved.yaml), beside the paper's values, as report.json and report.md.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace efish::studies {

struct ReportEntry {
  std::string quantity;
  std::optional<double> ours;    ///< nothing: not measurable from these runs
  nlohmann::ordered_json paper;  ///< a number, a text ("0.2-0.3", ">= 3 (target)") or null
  std::string unit;
};

/// Measures the report from the folder `out` of `efish paper` (the fig. 16 and unbounded-water
/// rows only when those runs are there). Throws InputError naming a missing or bad file.
std::vector<ReportEntry> MeasurePaperReport(const std::filesystem::path& out);

/// The rows of figs. 7-13 alone (the straight swim and the preset corner turn, with their
/// reference runs), the first rows of MeasurePaperReport.
std::vector<ReportEntry> MeasureOpenLoopReport(const std::filesystem::path& out);

/// The open-loop rows of `out`/2d and `out`/3d (`RunModels`) side by side with their ratio and
/// the paper's values, written to `out`/models.json ({"models": each run's elements and error
/// estimate, "rows": [{"quantity", "2d", "3d", "ratio_3d_2d", "paper", "unit"}]}) and
/// `out`/models.md, and returned. Throws InputError naming a run whose summary says another model.
nlohmann::ordered_json WriteModelsReport(const std::filesystem::path& out);

/// Writes `out`/report.json ([{"quantity", "ours", "paper", "unit"}]) and `out`/report.md.
void WritePaperReport(const std::filesystem::path& out, const std::vector<ReportEntry>& report);

}  // namespace efish::studies
