#include "efish/studies/sweep.h"

#include <omp.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <optional>
#include <random>

#include "efish/config/schema.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/scenario/scenario.h"
#include "efish/sim/simulator.h"

namespace efish::studies {

namespace {

constexpr int kSweepVersion = 1;
constexpr std::size_t kMaxRuns = 100000;

// The value of a node as one line of YAML (flow style, full precision).
std::string FlowText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Flow << n;
  return out.c_str();
}

// The plan's own keys, read by the schema (docs/sweep.md): `grid` and `random.uniform` are maps
// from scenario keys, read below once the schema has checked everything else.
struct RandomKeys {
  std::int64_t samples = 0;
  std::int64_t seed = 1;
  std::optional<YAML::Node> uniform;
  template <class V>
  void Visit(V& v) {
    v("samples", samples, schema::Range(1, static_cast<double>(kMaxRuns)).Required());
    v("seed", seed, schema::NonNegative());
    v("uniform", uniform);
  }
};

struct SweepKeys {
  int sweep_version = 0;
  std::string base;
  std::vector<std::string> set;
  bool keep_path = false;
  std::optional<YAML::Node> grid;
  std::optional<RandomKeys> random;
  template <class V>
  void Visit(V& v) {
    v("sweep_version", sweep_version, schema::Positive().Required());
    v("base", base, schema::Any().Required());
    v("set", set);
    v("keep_path", keep_path);
    v("grid", grid);
    v("random", random);
  }
};

// A finite number, or a list of them.
std::vector<double> Reals(const schema::Reader& r, const YAML::Node& n, const std::string& key) {
  auto real = [&](const YAML::Node& x, const std::string& k) {
    const std::optional<double> v = schema::FiniteNumber(x);
    if (!v) r.Fail(k, "expected a finite number", x);
    return *v;
  };
  if (n.IsScalar()) return {real(n, key)};
  if (!n.IsSequence() || n.size() == 0) r.Fail(key, "expected a number or a list of numbers", n);
  std::vector<double> v;
  for (std::size_t i = 0; i < n.size(); ++i)
    v.push_back(real(n[i], key + "[" + std::to_string(i) + "]"));
  return v;
}

// A swept key must name a scenario key: the base with that key set to its first value must not
// be refused for an unknown key (other refusals are the run's own, reported in its row).
void CheckParameter(const schema::Reader& r, const SweepPlan& plan, const YAML::Node& key_node,
                    const std::string& key, const std::string& first) {
  std::vector<std::string> set = plan.set;
  set.push_back(key + "=" + first);
  try {
    scenario::LoadScenario(plan.base, set);
  } catch (const InputError& e) {
    if (e.cause() == InputCause::kUnknownKey || e.cause() == InputCause::kBadOverride)
      r.Fail(key, "not a key of the base scenario: " + std::string(e.what()), key_node);
  }
}

// Two keys that set one value: the same key, or one a part of the other (`a.b` and `a.b[0]`,
// `a` and `a.b`). The later override would win in silence and the table would show a value the
// run did not use.
bool KeysOverlap(const std::string& a, const std::string& b) {
  auto within = [](const std::string& x, const std::string& y) {  // x is a part of y
    return x.size() > y.size() && x.compare(0, y.size(), y) == 0 &&
           (x[y.size()] == '.' || x[y.size()] == '[');
  };
  return a == b || within(a, b) || within(b, a);
}

// The swept keys (`map`'s keys, in plan.parameters' order) must not overlap one another or a
// key of `set`.
void CheckKeysApart(const schema::Reader& r, const SweepPlan& plan, const YAML::Node& map,
                    const std::string& where) {
  std::vector<std::string> set_keys;
  for (const std::string& item : plan.set) {
    std::string key = item.substr(0, item.find('='));
    while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
    set_keys.push_back(key);
  }
  std::size_t k = 0;
  for (const auto& kv : map) {
    const std::string& key = plan.parameters[k];
    for (std::size_t i = 0; i < k; ++i) {
      if (KeysOverlap(key, plan.parameters[i]))
        r.Fail(where + "." + key,
               "overlaps " + where + "." + plan.parameters[i] +
                   " (both set the same value): sweep each value by one key",
               kv.first);
    }
    for (std::size_t i = 0; i < set_keys.size(); ++i) {
      if (KeysOverlap(key, set_keys[i]))
        r.Fail(where + "." + key,
               "overlaps set[" + std::to_string(i) + "] ('" + plan.set[i] +
                   "'): a key is either fixed in set or swept, not both",
               kv.first);
    }
    ++k;
  }
}

}  // namespace

std::string SweepNumber(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

SweepPlan ParseSweep(const std::string& text, const std::string& source,
                     const std::filesystem::path& dir) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!doc || !doc.IsMap()) throw InputError(source + ": expected a map of keys at the top level");
  const YAML::Node root = doc;  // read only: a non-const node's [] would add the key
  schema::Reader r(doc, "", source);
  SweepKeys keys;
  keys.Visit(r);
  r.Finish();
  if (keys.sweep_version != kSweepVersion)
    r.Fail("sweep_version", "this efish reads version " + std::to_string(kSweepVersion),
           root["sweep_version"]);
  SweepPlan plan;
  plan.source = source;
  const YAML::Node base = root["base"];
  if (keys.base.empty())
    r.Fail("base", "expected the base scenario's file (relative to this file)", base);
  plan.base = std::filesystem::path(keys.base).is_relative() ? (dir / keys.base).lexically_normal()
                                                             : std::filesystem::path(keys.base);
  if (!std::filesystem::is_regular_file(plan.base))
    r.Fail("base", "no such file: " + plan.base.string(), base);
  plan.set = keys.set;
  try {  // the common overrides must make a valid scenario, of one electric model (a run's)
    scenario::CheckModelKeys(scenario::LoadScenario(plan.base, plan.set), plan.base.string());
  } catch (const InputError& e) {
    const bool set = static_cast<bool>(root["set"]);
    r.Fail(set ? "set" : "base",
           std::string("the base scenario with these overrides is refused: ") + e.what(),
           set ? root["set"] : base);
  }
  plan.keep_path = keys.keep_path;
  if (keys.grid.has_value() == keys.random.has_value())
    r.Fail(keys.grid ? "random" : "grid", "give exactly one of grid and random", root);
  if (keys.grid) {
    const YAML::Node grid = *keys.grid;
    plan.kind = "grid";
    if (!grid.IsMap() || grid.size() == 0)
      r.Fail("grid", "expected a map: scenario key -> list of values", grid);
    schema::CheckUniqueKeys(grid, "grid", source);
    std::vector<std::vector<std::string>> values;
    std::size_t total = 1;
    for (const auto& kv : grid) {
      const std::string key = kv.first.as<std::string>();
      const std::string where = "grid." + key;
      if (!kv.second.IsSequence() || kv.second.size() == 0)
        r.Fail(where, "expected a non-empty list of values", kv.second);
      std::vector<std::string> v;
      for (const auto& x : kv.second) {
        if (x.IsNull()) r.Fail(where, "a value is empty", x);
        v.push_back(FlowText(x));
      }
      CheckParameter(r, plan, kv.first, key, v.front());
      total *= v.size();
      if (total > kMaxRuns)
        r.Fail(where, "the grid has more than " + std::to_string(kMaxRuns) + " runs", kv.first);
      plan.parameters.push_back(key);
      values.push_back(std::move(v));
    }
    CheckKeysApart(r, plan, grid, "grid");
    // The Cartesian product, the first key varying slowest.
    for (std::size_t i = 0; i < total; ++i) {
      SweepPoint p;
      p.index = static_cast<int>(i);
      std::size_t rest = i;
      std::vector<std::string> chosen(values.size());
      for (std::size_t k = values.size(); k-- > 0;) {
        chosen[k] = values[k][rest % values[k].size()];
        rest /= values[k].size();
      }
      for (std::size_t k = 0; k < values.size(); ++k) {
        p.overrides.push_back(plan.parameters[k] + "=" + chosen[k]);
        p.values.push_back(chosen[k]);
      }
      plan.points.push_back(std::move(p));
    }
  } else {
    plan.kind = "random";
    const RandomKeys& random = *keys.random;
    const YAML::Node at = root["random"];
    const std::int64_t samples = random.samples, seed = random.seed;
    if (seed > 4294967295LL)
      r.Fail("random.seed", "expected an integer from 0 to 4294967295", at["seed"]);
    if (!random.uniform || !random.uniform->IsMap() || random.uniform->size() == 0)
      r.Fail("random.uniform",
             "expected a map: scenario key -> [low, high] (numbers, or lists of one length)",
             random.uniform ? *random.uniform : at);
    const YAML::Node uniform = *random.uniform;
    schema::CheckUniqueKeys(uniform, "random.uniform", source);
    struct Range {
      std::vector<double> lo, hi;
      bool scalar;
    };
    std::vector<Range> ranges;
    for (const auto& kv : uniform) {
      const std::string key = kv.first.as<std::string>();
      const std::string where = "random.uniform." + key;
      if (!kv.second.IsSequence() || kv.second.size() != 2)
        r.Fail(where, "expected [low, high]", kv.second);
      Range range{Reals(r, kv.second[0], where + "[0]"), Reals(r, kv.second[1], where + "[1]"),
                  kv.second[0].IsScalar()};
      if (range.lo.size() != range.hi.size() || kv.second[0].IsScalar() != kv.second[1].IsScalar())
        r.Fail(where, "low and high must have the same shape", kv.second);
      for (std::size_t c = 0; c < range.lo.size(); ++c) {
        if (!(range.lo[c] <= range.hi[c])) r.Fail(where, "expected low <= high", kv.second);
      }
      plan.parameters.push_back(key);
      ranges.push_back(range);
    }
    CheckKeysApart(r, plan, uniform, "random.uniform");
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (std::int64_t i = 0; i < samples; ++i) {
      SweepPoint p;
      p.index = static_cast<int>(i);
      for (std::size_t k = 0; k < ranges.size(); ++k) {
        std::string value;
        for (std::size_t c = 0; c < ranges[k].lo.size(); ++c) {
          const double x = ranges[k].lo[c] + (ranges[k].hi[c] - ranges[k].lo[c]) * unit(rng);
          value += (c ? ", " : "") + SweepNumber(x);
        }
        if (!ranges[k].scalar) value = "[" + value + "]";
        p.overrides.push_back(plan.parameters[k] + "=" + value);
        p.values.push_back(value);
      }
      plan.points.push_back(std::move(p));
    }
    std::size_t k = 0;
    for (const auto& kv : uniform) {
      CheckParameter(r, plan, kv.first, plan.parameters[k], plan.points[0].values[k]);
      ++k;
    }
  }
  return plan;
}

std::string SweepPlanToYaml(const SweepPlan& plan) {
  YAML::Node n;
  n["sweep_version"] = kSweepVersion;
  n["base"] = plan.base.string();
  n["set"] = YAML::Node(YAML::NodeType::Sequence);
  for (const std::string& o : plan.set) n["set"].push_back(o);
  n["keep_path"] = plan.keep_path;
  n["kind"] = plan.kind;
  n["parameters"] = YAML::Node(YAML::NodeType::Sequence);
  for (const std::string& k : plan.parameters) n["parameters"].push_back(k);
  n["parameters"].SetStyle(YAML::EmitterStyle::Flow);
  n["runs"] = YAML::Node(YAML::NodeType::Sequence);
  for (const SweepPoint& p : plan.points) {
    YAML::Node run(YAML::NodeType::Sequence);
    for (const std::string& o : p.overrides) run.push_back(o);
    run.SetStyle(YAML::EmitterStyle::Flow);
    n["runs"].push_back(run);
  }
  return schema::EmitYaml(n);
}

SweepPlan LoadSweep(const std::filesystem::path& file) {
  if (std::filesystem::exists(file) && !std::filesystem::is_regular_file(file))
    throw InputError(file.string() + ": not a regular file");
  return ParseSweep(ReadTextFile(file), file.string(), file.parent_path());
}

namespace {

// A row's result columns, in order, between `status` and `error` (docs/sweep.md): a run's row
// sets each (null when the run failed), and sweep.csv has each, whatever rows it holds.
constexpr const char* kResultColumns[] = {
    "end_reason",        "sim_time_s",   "mean_speed_m_s",  "final_x_m", "final_y_m",
    "final_heading_deg", "contact_s",    "first_contact_s", "contacts",  "coverage",
    "path_length_m",     "safe_explore", "electric_solves", "elements",  "electric_model"};

}  // namespace

nlohmann::ordered_json RunSweepPoint(const SweepPlan& plan, const SweepPoint& point) {
  nlohmann::ordered_json row;
  row["index"] = point.index;
  for (std::size_t k = 0; k < plan.parameters.size(); ++k)
    row[plan.parameters[k]] = point.values[k];
  const auto start = std::chrono::steady_clock::now();
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);  // one thread per run: the rows do not depend on how runs are spread
  try {
    std::vector<std::string> set = plan.set;
    set.insert(set.end(), point.overrides.begin(), point.overrides.end());
    const scenario::Scenario s = scenario::LoadScenario(plan.base, set);
    scenario::CheckModelKeys(s, plan.base.string());
    sim::Simulator sim(s);
    const sim::SimulationResult r = sim.Run();
    const auto& cols = r.series.columns();
    auto column = [&](const char* name) {
      return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
    };
    const std::size_t cx = column("x_m"), cy = column("y_m"), ch = column("heading_deg");
    const bool rows = r.series.rows() > 0 && ch < cols.size();
    auto last = [&](std::size_t c) {
      return rows ? nlohmann::ordered_json(r.series.at(r.series.rows() - 1, c))
                  : nlohmann::ordered_json(nullptr);
    };
    row["status"] = "ok";
    row["end_reason"] = r.end_reason;
    row["sim_time_s"] = r.sim_time_s;
    row["mean_speed_m_s"] = r.mean_speed_m_s;
    row["final_x_m"] = last(cx);
    row["final_y_m"] = last(cy);
    row["final_heading_deg"] = last(ch);
    row["contact_s"] = r.contact_ticks / s.electric.rate_hz;
    row["first_contact_s"] = std::isnan(r.first_contact_s)
                                 ? nlohmann::ordered_json(nullptr)
                                 : nlohmann::ordered_json(r.first_contact_s);
    row["contacts"] = r.exploration.contacts;
    row["coverage"] = r.exploration.coverage ? nlohmann::ordered_json(*r.exploration.coverage)
                                             : nlohmann::ordered_json(nullptr);
    row["path_length_m"] = r.exploration.path_length_m;
    row["safe_explore"] = r.exploration.safe_explore;
    row["electric_solves"] = r.electric_solves;
    row["elements"] = r.elements;
    row["electric_model"] = ToString(s.electric.model);
    row["error"] = "";
    if (plan.keep_path && rows) {  // the nose's path at 4 Hz and its last sample
      nlohmann::ordered_json path = nlohmann::ordered_json::array();
      const std::size_t every = std::max<std::size_t>(1, std::lround(s.electric.rate_hz / 4.0));
      for (std::size_t i = 0; i < r.series.rows(); ++i) {
        if (i % every == 0 || i + 1 == r.series.rows())
          path.push_back({r.series.at(i, cx), r.series.at(i, cy)});
      }
      row["nose_path_m"] = path;
      nlohmann::ordered_json touches = nlohmann::ordered_json::array();
      for (const Vec2& p : r.exploration.contact_points_m) touches.push_back({p.x(), p.y()});
      row["contact_points_m"] = touches;
    }
  } catch (const std::exception& e) {
    row["status"] = "error";
    for (const char* k : kResultColumns) row[k] = nullptr;
    row["error"] = dynamic_cast<const InputError*>(&e) ? std::string(e.what())
                                                       : std::string("internal error: ") + e.what();
  }
  omp_set_num_threads(threads);
  row["wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return row;
}

SweepExecutor ThreadExecutor(int threads) {
  return
      [threads](const std::vector<int>& pending, const SweepRunFn& run, const SweepDoneFn& done) {
        if (threads <= 1) {
          for (int i : pending) done(i, run(i));
          return;
        }
        std::exception_ptr failure;
        const long n = static_cast<long>(pending.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
        for (long k = 0; k < n; ++k) {
          nlohmann::ordered_json row = run(pending[k]);
#pragma omp critical(efish_sweep_done)
          {
            if (!failure) {
              try {
                done(pending[k], row);
              } catch (...) {
                failure = std::current_exception();
              }
            }
          }
        }
        if (failure) std::rethrow_exception(failure);
      };
}

namespace {

// A simulated time for the progress line ("0.6 s").
std::string Seconds(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g s", t);
  return buf;
}

std::string RunFile(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%05d.json", index);
  return buf;
}

// What makes a run: a kept row is reused only for the same base and overrides.
// What makes a run's row: its base and overrides, and the digest of the scenario they resolve
// to now (an edited base file changes it: its kept runs are redone), or the error that refuses
// it.
nlohmann::ordered_json RunKey(const SweepPlan& plan, const SweepPoint& p) {
  std::vector<std::string> set = plan.set;
  set.insert(set.end(), p.overrides.begin(), p.overrides.end());
  std::string digest;
  try {
    digest = scenario::ScenarioDigest(scenario::LoadScenario(plan.base, set));
  } catch (const InputError& e) {
    digest = std::string("refused: ") + e.what();
  }
  return {{"base", plan.base.string()},
          {"overrides", set},
          {"keep_path", plan.keep_path},
          {"scenario_digest", digest}};
}

std::string CsvCell(const nlohmann::ordered_json& v) {
  std::string text;
  if (v.is_null()) return "";
  if (v.is_string()) {
    text = v.get<std::string>();
  } else if (v.is_number_float()) {
    text = SweepNumber(v.get<double>());
  } else {
    text = v.dump();
  }
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text)
    quoted += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return quoted + "\"";
}

void WriteOrderedJson(const std::filesystem::path& path, const nlohmann::ordered_json& j) {
  WriteFileAtomic(path, j.dump(2) + "\n");
}

// sweep.csv: one row per run, no wall-clock column (the file is the same however it was run).
// The columns are the plan's and the fixed ones, not a row's keys: a row kept from an older
// efish may lack one (an empty cell then).
std::string SweepCsv(const SweepPlan& plan, const std::vector<nlohmann::ordered_json>& rows) {
  std::vector<std::string> cols = {"index"};
  cols.insert(cols.end(), plan.parameters.begin(), plan.parameters.end());
  cols.push_back("status");
  cols.insert(cols.end(), std::begin(kResultColumns), std::end(kResultColumns));
  cols.push_back("error");
  std::string text;
  for (std::size_t c = 0; c < cols.size(); ++c) text += (c ? "," : "") + CsvCell(cols[c]);
  text += "\n";
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < cols.size(); ++c)
      text += (c ? "," : "") + CsvCell(row.contains(cols[c]) ? row[cols[c]] : nullptr);
    text += "\n";
  }
  return text;
}

}  // namespace

SweepOutcome RunSweep(const SweepPlan& plan, const std::filesystem::path& out,
                      const SweepExecutor& executor, const SweepOptions& options) {
  const std::filesystem::path runs_dir = out / "runs";
  std::error_code ec;
  std::filesystem::create_directories(runs_dir, ec);
  if (ec || !std::filesystem::is_directory(runs_dir))
    throw InputError(runs_dir.string() + ": cannot create the folder: " + ec.message());
  const int n = static_cast<int>(plan.points.size());
  std::vector<std::optional<nlohmann::ordered_json>> rows(n);
  SweepOutcome outcome;
  outcome.runs = n;
  // Runs a previous sweep finished (the same base, overrides and resolved scenario) are kept;
  // other files go. The keys are taken now, before any run, from the files as they are now.
  std::vector<nlohmann::ordered_json> keys(n);
  for (int i = 0; i < n; ++i) keys[i] = RunKey(plan, plan.points[i]);
  for (const auto& entry : std::filesystem::directory_iterator(runs_dir)) {
    const std::string name = entry.path().filename().string();
    int index = -1;
    if (name.size() == 10 && name.substr(5) == ".json") {
      try {
        index = std::stoi(name.substr(0, 5));
      } catch (const std::exception&) {
      }
    }
    bool keep = false;
    if (!options.fresh && index >= 0 && index < n) {
      try {
        const auto kept = nlohmann::ordered_json::parse(ReadTextFile(entry.path()));
        if (kept.at("key") == keys[index]) {
          rows[index] = kept.at("row");
          keep = true;
        }
      } catch (const std::exception&) {  // unreadable: run it again
      }
    }
    if (!keep) std::filesystem::remove(entry.path(), ec);
  }
  std::vector<int> pending;
  for (int i = 0; i < n; ++i) {
    if (rows[i]) {
      ++outcome.reused;
    } else {
      pending.push_back(i);
    }
  }
  if (options.progress) {
    std::printf("[sweep] %s: %d runs (%s over %zu key%s), %d already done in %s, %zu to run\n",
                plan.source.c_str(), n, plan.kind.c_str(), plan.parameters.size(),
                plan.parameters.size() == 1 ? "" : "s", outcome.reused, out.c_str(),
                pending.size());
    std::fflush(stdout);
  }
  const auto start = std::chrono::steady_clock::now();
  executor(
      pending, [&](int i) { return RunSweepPoint(plan, plan.points[i]); },
      [&](int i, const nlohmann::ordered_json& row) {
        WriteOrderedJson(runs_dir / RunFile(i),
                         nlohmann::ordered_json{{"key", keys[i]}, {"row", row}});
        rows[i] = row;
        ++outcome.computed;
        if (options.progress) {
          const double elapsed =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          const double left = elapsed / outcome.computed * (pending.size() - outcome.computed);
          const std::string what = row["status"] == "ok"
                                       ? row["end_reason"].get<std::string>() + " after " +
                                             Seconds(row["sim_time_s"].get<double>())
                                       : "error: " + row["error"].get<std::string>();
          std::printf("[sweep] run %d: %s; %d of %zu done, about %.0f s left\n", i, what.c_str(),
                      outcome.computed, pending.size(), left);
          std::fflush(stdout);
        }
      });
  std::vector<nlohmann::ordered_json> all;
  for (int i = 0; i < n; ++i) {
    if (!rows[i]) throw InternalError("sweep: run " + std::to_string(i) + " has no row");
    all.push_back(*rows[i]);
  }
  for (const auto& r : all) outcome.failed += r["status"] == "ok" ? 0 : 1;
  const int failed = outcome.failed;
  WriteFileAtomic(out / "sweep.csv", SweepCsv(plan, all));
  nlohmann::ordered_json summary = {{"sweep", plan.source},
                                    {"base", plan.base.string()},
                                    {"set", plan.set},
                                    {"kind", plan.kind},
                                    {"parameters", plan.parameters},
                                    {"runs", n},
                                    {"failed", failed},
                                    {"rows", all}};
  WriteOrderedJson(out / "sweep.json", summary);
  if (options.progress) {
    std::printf("[sweep] %d runs (%d reused, %d computed, %d failed); %s and %s\n", n,
                outcome.reused, outcome.computed, failed, (out / "sweep.csv").c_str(),
                (out / "sweep.json").c_str());
    std::fflush(stdout);
  }
  return outcome;
}

std::vector<nlohmann::ordered_json> SweepRows(const std::filesystem::path& out) {
  const auto j = nlohmann::ordered_json::parse(ReadTextFile(out / "sweep.json"));
  return j.at("rows").get<std::vector<nlohmann::ordered_json>>();
}

}  // namespace efish::studies
