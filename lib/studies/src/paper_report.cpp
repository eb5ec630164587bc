#include "efish/studies/paper_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/scenario/scenario.h"

namespace efish::studies {

namespace {

namespace fs = std::filesystem;
using Column = std::vector<double>;

// One run's time series, by column name.
class Series {
 public:
  explicit Series(const fs::path& dir) {
    const fs::path path = dir / "timeseries.csv";
    data_ = ParseCsv(ReadTextFile(path), path.string());
    source_ = path.string();
  }
  std::size_t rows() const { return data_.cells.size(); }
  Column operator[](const std::string& name) const {
    const std::size_t c = data_.Column(name, source_);
    Column out(rows());
    for (std::size_t r = 0; r < rows(); ++r) out[r] = std::stod(data_.cells[r][c]);
    return out;
  }

 private:
  CsvData data_;
  std::string source_;
};

double Min(const Column& x, const std::vector<bool>& w) {
  double m = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < x.size(); ++k)
    if (w[k]) m = std::min(m, x[k]);
  return m;
}

// Peak to peak over the samples where w holds.
double Ptp(const Column& x, const std::vector<bool>& w) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (!w[k]) continue;
    lo = std::min(lo, x[k]);
    hi = std::max(hi, x[k]);
  }
  return hi - lo;
}

// Linear interpolation at x of the points (xp, fp), xp increasing; clamped at the ends.
double Interp(double x, const Column& xp, const Column& fp) {
  if (x <= xp.front()) return fp.front();
  if (x >= xp.back()) return fp.back();
  const std::size_t j = std::upper_bound(xp.begin(), xp.end(), x) - xp.begin() - 1;
  if (xp[j] == x) return fp[j];
  const double slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]);
  return slope * (x - xp[j]) + fp[j];
}

// The centred running mean over `win` samples at k (win odd; k at least win/2 from the ends).
double Centred(const Column& x, std::size_t k, std::size_t win) {
  double s = 0.0;
  for (std::size_t i = k - win / 2; i <= k + win / 2; ++i) s += x[i] * (1.0 / win);
  return s;
}

nlohmann::json ReadJson(const fs::path& path) {
  try {
    return nlohmann::json::parse(ReadTextFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not valid JSON: " + e.what());
  }
}

const scenario::ObjectOptions& ObjectNamed(const scenario::Scenario& s, const std::string& name,
                                           const fs::path& source) {
  for (const scenario::ObjectOptions& o : s.objects)
    if (o.name == name) return o;
  throw InputError(source.string() + ": objects: no object named '" + name + "'");
}

// Adds a row to `report`. A quantity its runs cannot give (a run too short for a period, a
// window with no samples: NaN or an infinite extreme) is n/a, never a number.
auto Adder(std::vector<ReportEntry>& report) {
  return [&report](const std::string& quantity, std::optional<double> ours,
                   nlohmann::ordered_json paper, const std::string& unit) {
    if (ours && !std::isfinite(*ours)) ours.reset();
    report.push_back({quantity, ours, std::move(paper), unit});
  };
}

// A measured value as the reports print it, and the paper's.
std::string Printed(std::optional<double> v) {
  char buf[32] = "n/a";
  if (v) std::snprintf(buf, sizeof buf, "%.3g", *v);
  return buf;
}
std::string Printed(const nlohmann::ordered_json& paper) {
  return paper.is_null() ? "-" : paper.is_string() ? paper.get<std::string>() : paper.dump();
}
nlohmann::ordered_json Json(std::optional<double> v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

std::vector<ReportEntry> MeasureOpenLoopReport(const fs::path& out) {
  std::vector<ReportEntry> report;
  const auto q = Adder(report);

  // ---- figs. 7, 9: the straight swim past A (right) and B (left), with and without them ----
  const fs::path straight_yaml = out / "straight" / "scenario.resolved.yaml";
  const scenario::Scenario straight = scenario::LoadScenario(straight_yaml);
  const double period = 1.0 / straight.robot.gait.frequency_hz;
  const Series d(out / "straight"), f(out / "straight_free");
  const std::size_t n = std::min(d.rows(), f.rows());
  auto first = [n](Column c) {
    c.resize(n);
    return c;
  };
  const Column t = first(d["t_s"]), x = first(d["x_m"]);
  std::vector<bool> full(n);
  for (std::size_t k = 0; k < n; ++k) full[k] = t[k] > period;
  // The wall ahead: the robot swims along +x toward the tank's far side.
  const double xmax = straight.tank.center_m.x() + 0.5 * straight.tank.size_m.x();
  std::array<Column, 4> rel;  // Ibar_i / Ibar_i without the objects - 1
  for (int i = 1; i <= 3; ++i) {
    const Column a = first(d["Ibar" + std::to_string(i) + "_A"]);
    const Column b = first(f["Ibar" + std::to_string(i) + "_A"]);
    rel[i].resize(n);
    for (std::size_t k = 0; k < n; ++k) rel[i][k] = a[k] / b[k] - 1;
  }
  const Vec2 A = ObjectNamed(straight, "A", straight_yaml).center_m.xy;
  const Vec2 B = ObjectNamed(straight, "B", straight_yaml).center_m.xy;
  // The period mean trails by half a period (~0.1 m at 0.17 m/s) and the side electrodes sit
  // 65 mm behind the nose, so an object's response peaks ~0.2 m past it: the two objects'
  // windows split at their midpoint shifted by 0.2 m.
  const double split = 0.5 * (A.x() + B.x()) + 0.2;
  auto drop = [&](int i, const Vec2& centre) -> std::optional<double> {
    std::vector<bool> w(n);
    bool any = false;
    for (std::size_t k = 0; k < n; ++k) {
      w[k] = full[k] && (centre.x() < split ? x[k] < split : x[k] >= split);
      any |= w[k];
    }
    if (!any) return std::nullopt;
    return -100 * Min(rel[i], w);
  };
  q("I1 drop near B (left), mean currents", drop(1, B), 15, "%");
  q("I1 change near A (right)", drop(1, A), 0, "%");
  q("I3 drop near A (right)", drop(3, A), 10, "%");
  q("I3 change near B (left)", drop(3, B), 0, "%");
  q("I2 drop near A", drop(2, A), 8, "%");
  q("I2 drop near B", drop(2, B), 8, "%");
  // The wall: in the run without objects, where the mean front current departs by 1 % and by
  // 2 % from its value 0.5 m from the wall (the paper: noticeable within about 0.2-0.3 m).
  const Column fx = first(f["x_m"]), f2 = first(f["Ibar2_A"]);
  Column wf(n), wf_rev(n), f2_rev(n);
  for (std::size_t k = 0; k < n; ++k) wf[k] = xmax - fx[k];
  std::reverse_copy(wf.begin(), wf.end(), wf_rev.begin());
  std::reverse_copy(f2.begin(), f2.end(), f2_rev.begin());
  const double ref = Interp(0.5, wf_rev, f2_rev);
  for (const int pct : {1, 2}) {
    std::optional<double> onset;
    for (std::size_t k = 0; k < n; ++k) {
      if (std::abs(f2[k] / ref - 1) > pct / 100.0 && wf[k] < 0.5)
        onset = std::max(onset.value_or(-std::numeric_limits<double>::infinity()), wf[k]);
    }
    q("wall effect on mean I2 (" + std::to_string(pct) +
          " % below its value at d = 0.5 m) from d =",
      onset, "0.2-0.3", "m");
  }
  q("mean I2 drop at the wall (last sample, no objects)", 100 * (1 - f2.back() / ref), nullptr,
    "%");
  // Undulation ripple: the raw current against its centred period mean (the recorded mean trails
  // by half a period), and what is left of it in the mean (the mean against its own centred
  // mean), away from both ends.
  Column dt(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) dt[k] = t[k + 1] - t[k];
  std::sort(dt.begin(), dt.end());
  const double median =
      dt.size() % 2 ? dt[dt.size() / 2] : 0.5 * (dt[dt.size() / 2 - 1] + dt[dt.size() / 2]);
  const std::size_t win = static_cast<std::size_t>(std::nearbyint(period / median));
  for (const int i : {1, 3}) {
    const Column raw = first(d["I" + std::to_string(i) + "_A"]);
    const Column mean = first(d["Ibar" + std::to_string(i) + "_A"]);
    double dev_raw = 0.0, dev_mean = 0.0, sum_raw = 0.0, sum_mean = 0.0;
    for (std::size_t k = win; k + win < n; ++k) {
      dev_raw = std::max(dev_raw, std::abs(raw[k] - Centred(raw, k, win)));
      dev_mean = std::max(dev_mean, std::abs(mean[k] - Centred(mean, k, win)));
      sum_raw += raw[k];
      sum_mean += mean[k];
    }
    const double count = static_cast<double>(n - 2 * win);
    const double ripple = 100 * dev_raw / (sum_raw / count);
    const double left = 100 * dev_mean / (sum_mean / count);
    const std::string I = "I" + std::to_string(i);
    q("undulation ripple of " + I + " (max deviation from its period mean)", ripple, 7, "%");
    q("ripple left in the mean of " + I, left, nullptr, "%");
    q("ripple reduction by the period mean (" + I + ")", ripple / std::max(left, 1e-12),
      ">= 5 (target)", "x");
  }

  // ---- figs. 10, 11, 13: the preset corner turn, between C and E (its schedule's times) ----
  const fs::path corner_yaml = out / "corner_turn" / "scenario.resolved.yaml";
  const scenario::Scenario corner = scenario::LoadScenario(corner_yaml);
  if (corner.control.schedule.size() < 2)
    throw InputError(corner_yaml.string() + ": control.schedule: expected the turn's C and E");
  const double C = corner.control.schedule[0].t_s, E = corner.control.schedule[1].t_s;
  struct Variation {
    double mean, corrected;
    std::vector<bool> window;
  };
  auto variations = [&](const Series& s, double lo, std::size_t rows) {
    Column st = s["t_s"], m = s["Ibar3_A"], c = s["Ic3_A"];
    st.resize(rows), m.resize(rows), c.resize(rows);
    std::vector<bool> w(rows);
    for (std::size_t k = 0; k < rows; ++k) w[k] = st[k] >= lo - 1e-9 && st[k] <= E + 1e-9;
    return Variation{Ptp(m, w), Ptp(c, w), w};
  };
  const Series c(out / "corner_turn");
  for (const double lo : {C, C + period}) {
    const std::string span = lo == C ? "between C and E" : "between C + one period and E";
    const Variation v = variations(c, lo, c.rows());
    q("variation of mean I3 " + span, 1e6 * v.mean, nullptr, "uA");
    q("variation of corrected I3 " + span, 1e6 * v.corrected, nullptr, "uA");
    q("reduction of the I3 variation by the correction (" + span + ")",
      v.mean / std::max(v.corrected, 1e-30),
      lo == C ? nlohmann::ordered_json(">= 3 (target)") : nlohmann::ordered_json(nullptr), "x");
  }
  if (fs::exists(out / "corner_turn_free" / "timeseries.csv")) {
    const Series cf(out / "corner_turn_free");
    const Variation v = variations(cf, C, cf.rows());
    q("same turn in unbounded water: variation of mean I3 between C and E", 1e6 * v.mean, nullptr,
      "uA");
    q("same turn in unbounded water: variation of corrected I3 between C and E", 1e6 * v.corrected,
      nullptr, "uA");
    q("same turn in unbounded water: reduction by the correction",
      v.mean / std::max(v.corrected, 1e-30), ">= 3 (target)", "x");
    // The body moves the same in both runs (the tank only changes the field), so the tank run's
    // corrected I3 minus the unbounded run's is the tank's own influence along the path: what
    // the correction leaves because it is not a curvature effect.
    const std::size_t m = std::min(c.rows(), cf.rows());
    const Column cx = c["x_m"], cy = c["y_m"], fx2 = cf["x_m"], fy2 = cf["y_m"];
    bool same_path = true;
    for (std::size_t k = 0; k < m; ++k) {
      same_path &= std::abs(cx[k] - fx2[k]) <= 1e-8 + 1e-5 * std::abs(fx2[k]);
      same_path &= std::abs(cy[k] - fy2[k]) <= 1e-8 + 1e-5 * std::abs(fy2[k]);
    }
    if (same_path) {
      const std::vector<bool> w = variations(c, C, m).window;
      const Column a = c["Ic3_A"], b = cf["Ic3_A"];
      Column diff(m);
      for (std::size_t k = 0; k < m; ++k) diff[k] = a[k] - b[k];
      q("variation between C and E of the tank's influence on corrected I3 (tank - unbounded, "
        "same path)",
        1e6 * Ptp(diff, w), nullptr, "uA");
    }
  }

  return report;
}

std::vector<ReportEntry> MeasurePaperReport(const fs::path& out) {
  std::vector<ReportEntry> report = MeasureOpenLoopReport(out);
  const auto q = Adder(report);

  // ---- figs. 14, 15: closed-loop corner avoidance ----
  const nlohmann::json avoidance = ReadJson(out / "corner_avoidance" / "summary.json");
  q("closed-loop corner scenario: time with the head in the tank",
    avoidance.at("sim_time_s").get<double>(), ">= 60 (target)", "s");
  q("closed-loop corner scenario: time the body touched a wall",
    avoidance.value("contact_ticks", 0.0) / avoidance.at("electric_rate_hz").get<double>(), nullptr,
    "s");

  // ---- fig. 16: the closed-loop runs in the empty tank and with the object ----
  std::vector<fs::path> runs;
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fig16_", 0) == 0 && fs::is_regular_file(entry.path() / "timeseries.csv"))
      runs.push_back(entry.path());
  }
  std::sort(runs.begin(), runs.end());
  for (const char* kind : {"empty", "object"}) {
    double sum = 0.0;
    int count = 0;
    for (const fs::path& r : runs) {
      const bool object = r.filename().string().find("object") != std::string::npos;
      if (object != (std::string(kind) == "object")) continue;
      // Until the first touch of a wall or the object (the runs slide along them after it),
      // or the end of the run.
      const nlohmann::json summary = ReadJson(r / "summary.json");
      const nlohmann::json& first = summary.at("first_contact_s");
      sum += first.is_null() ? summary.at("sim_time_s").get<double>() : first.get<double>();
      ++count;
    }
    if (count) {
      q(std::string("fig. 16 runs (") + kind + "): mean time before the first touch (60 s max)",
        sum / count, "quite long", "s");
    }
  }
  return report;
}

void WritePaperReport(const fs::path& out, const std::vector<ReportEntry>& report) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  std::string md =
      "# Reproduction of the paper's studies\n\n"
      "Geometry of the tank, objects and start points: the scenarios of paper/ (the paper does "
      "not give them).\n\n"
      "| quantity | ours | paper | unit |\n|---|---|---|---|\n";
  for (const ReportEntry& r : report) {
    j.push_back(
        {{"quantity", r.quantity}, {"ours", Json(r.ours)}, {"paper", r.paper}, {"unit", r.unit}});
    md += "| " + r.quantity + " | " + Printed(r.ours) + " | " + Printed(r.paper) + " | " + r.unit +
          " |\n";
  }
  WriteFileAtomic(out / "report.json", j.dump(2) + "\n");
  WriteFileAtomic(out / "report.md", md);
}

nlohmann::ordered_json WriteModelsReport(const fs::path& out) {
  nlohmann::ordered_json models = nlohmann::ordered_json::object();
  std::vector<std::vector<ReportEntry>> reports;
  for (const std::string model : {"2d", "3d"}) {
    // Each run's own summary says which model made it: a folder of the other model (or of
    // `efish paper`, with no 2d/ and 3d/) is refused, never compared.
    nlohmann::ordered_json runs = nlohmann::ordered_json::object();
    for (const char* run : {"straight", "straight_free", "corner_turn", "corner_turn_free"}) {
      const fs::path path = out / model / run / "summary.json";
      const nlohmann::json summary = ReadJson(path);
      const std::string made = summary.value("model", "");
      if (made != model)
        throw InputError(path.string() + ": model: '" + made + "', expected '" + model +
                         "' (the runs of `efish paper --study models`)");
      runs[run] = {{"elements", summary.at("elements")},
                   {"current_error_estimate_relative",
                    summary.value("current_error_estimate_relative", nlohmann::json())},
                   {"electric_time_s", summary.at("electric_time_s")}};
    }
    models[model] = runs;
    reports.push_back(MeasureOpenLoopReport(out / model));
  }
  const std::vector<ReportEntry>&two = reports[0], &three = reports[1];
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  std::string md =
      "# The paper's open-loop figures on both electric models\n\n"
      "`efish paper --study models`: the straight swim past A and B and the preset corner turn "
      "(figs. 7-13), each with its reference run, on the 2-D model (2d/) and on the 3-D model "
      "(3d/). 3-D / 2-D is the ratio of the two columns.\n\n";
  for (const char* model : {"2d", "3d"}) {
    const nlohmann::ordered_json& s = models[model]["straight"];
    md += std::string("- ") + (model == std::string("2d") ? "2-D" : "3-D") +
          " model: " + std::to_string(s["elements"].get<long>()) + " elements in the straight swim";
    if (!s["current_error_estimate_relative"].is_null()) {
      char buf[64];
      std::snprintf(buf, sizeof buf, ", the currents' error estimate %.2g",
                    s["current_error_estimate_relative"].get<double>());
      md += buf;
    }
    md += "\n";
  }
  md += "\n| quantity | 2-D | 3-D | 3-D / 2-D | paper | unit |\n|---|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < two.size(); ++k) {
    if (k >= three.size() || three[k].quantity != two[k].quantity)
      throw InternalError("models report: the two models' rows differ");
    std::optional<double> ratio;
    if (two[k].ours && three[k].ours && *two[k].ours != 0.0) ratio = *three[k].ours / *two[k].ours;
    rows.push_back({{"quantity", two[k].quantity},
                    {"2d", Json(two[k].ours)},
                    {"3d", Json(three[k].ours)},
                    {"ratio_3d_2d", Json(ratio)},
                    {"paper", two[k].paper},
                    {"unit", two[k].unit}});
    md += "| " + two[k].quantity + " | " + Printed(two[k].ours) + " | " + Printed(three[k].ours) +
          " | " + Printed(ratio) + " | " + Printed(two[k].paper) + " | " + two[k].unit + " |\n";
  }
  nlohmann::ordered_json j = {{"models", models}, {"rows", rows}};
  WriteFileAtomic(out / "models.json", j.dump(2) + "\n");
  WriteFileAtomic(out / "models.md", md);
  return j;
}

}  // namespace efish::studies
