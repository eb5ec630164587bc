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

/// Writes `out`/report.json ([{"quantity", "ours", "paper", "unit"}]) and `out`/report.md.
void WritePaperReport(const std::filesystem::path& out, const std::vector<ReportEntry>& report);

}  // namespace efish::studies
