// Parameter sweeps (docs/sweep.md): a base scenario, overrides common to every run, and a grid or
// random samples of any scenario keys. Each run's summary is one row of DIR/sweep.csv; each
// finished run is also kept as DIR/runs/NNNNN.json so that an interrupted sweep resumes without
// redoing it. How the runs are spread (one thread, the cores of one machine, MPI ranks) is the
// executor's business: the rows do not depend on it, since every run is computed on one thread.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace efish::studies {

/// One run: the overrides that make it (after the sweep's common ones) and the swept values.
struct SweepPoint {
  int index = 0;
  std::vector<std::string> overrides;  ///< "key.path=value", the value as YAML text
  std::vector<std::string> values;     ///< the value of each parameter, as YAML flow text
};

struct SweepPlan {
  std::string source;                   ///< the sweep file, for messages
  std::filesystem::path base;           ///< the base scenario
  std::vector<std::string> set;         ///< overrides applied to every run
  std::string kind;                     ///< "grid" or "random"
  std::vector<std::string> parameters;  ///< the swept keys, in file order
  std::vector<SweepPoint> points;
  bool keep_path = false;  ///< also keep each run's nose path (4 Hz) in its JSON row
};

/// A number as a sweep writes it into an override: 17 significant digits, so that it parses
/// back to the same double.
std::string SweepNumber(double x);

/// Reads a sweep file (docs/sweep.md). Throws InputError naming the file, line and key.
SweepPlan LoadSweep(const std::filesystem::path& file);
/// The same from text; `dir` is the folder `base` is relative to.
SweepPlan ParseSweep(const std::string& text, const std::string& source,
                     const std::filesystem::path& dir);

/// The plan resolved, as YAML (`efish sweep --check`): its keys with the base as a path from
/// here, the swept keys, and each run's overrides in order.
std::string SweepPlanToYaml(const SweepPlan& plan);

/// Runs one point on the calling thread. Never throws for a bad sample or a failing run: the
/// row then has status "error" and the message.
nlohmann::ordered_json RunSweepPoint(const SweepPlan& plan, const SweepPoint& point);

/// Runs `run(i)` for every index of `pending` and hands each row to `done(i, row)`, one call at
/// a time, on the calling thread, as runs finish (in any order).
using SweepRunFn = std::function<nlohmann::ordered_json(int)>;
using SweepDoneFn = std::function<void(int, const nlohmann::ordered_json&)>;
using SweepExecutor = std::function<void(const std::vector<int>& pending, const SweepRunFn& run,
                                         const SweepDoneFn& done)>;

/// The runs spread over `threads` OpenMP threads of this process (1: in order, serially).
SweepExecutor ThreadExecutor(int threads);

struct SweepOptions {
  bool fresh = false;    ///< ignore the finished runs a previous sweep left in DIR
  bool progress = true;  ///< a line per finished run, with the time left
};

struct SweepOutcome {
  int runs = 0, reused = 0, computed = 0, failed = 0;
};

/// Runs the plan into `out`: keeps DIR/runs/NNNNN.json as runs finish, reuses the ones a
/// previous sweep of the same runs left there, and writes DIR/sweep.csv and DIR/sweep.json.
SweepOutcome RunSweep(const SweepPlan& plan, const std::filesystem::path& out,
                      const SweepExecutor& executor, const SweepOptions& options = {});

/// The rows of DIR/sweep.json, in index order (for a study built on a sweep).
std::vector<nlohmann::ordered_json> SweepRows(const std::filesystem::path& out);

}  // namespace efish::studies
