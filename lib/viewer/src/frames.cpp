#include "efish/viewer/frames.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/model/robot_geometry.h"
#include "efish/model/scene.h"
#include "efish/scenario/mapping.h"

namespace efish::viewer {

namespace {

double Round(double x, double unit) {
  return std::round(x / unit) * unit;
}

nlohmann::json ReadJsonFile(const std::filesystem::path& path) {
  const std::string text = ReadTextFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path.string() + ": not JSON (" + e.what() + ")");
  }
}

// A cell of `d` as a number (finite unless `nan_ok`); InputError naming the file, line and
// column otherwise.
double Cell(const CsvData& d, std::size_t row, std::size_t col, const std::string& source,
            bool nan_ok = false) {
  const std::string& c = d.cells[row][col];
  char* end = nullptr;
  const double v = std::strtod(c.c_str(), &end);
  if (c.empty() || end != c.c_str() + c.size() || std::isinf(v) || (std::isnan(v) && !nan_ok))
    throw InputError(source + ":" + std::to_string(d.line_numbers[row]) + ": column '" +
                     d.columns[col] + "': '" + c + "' is not a " +
                     (nan_ok ? "number" : "finite number"));
  return v;
}

}  // namespace

const std::vector<std::string>& TraceColumns() {
  static const std::vector<std::string> columns = {
      "t_s",   "x_m",     "y_m",     "heading_deg", "I1_A",    "I2_A",         "I3_A",  "I4_A",
      "I5_A",  "Ibar1_A", "Ibar2_A", "Ibar3_A",     "Ibar4_A", "Ibar5_A",      "Ic1_A", "Ic2_A",
      "Ic3_A", "Ic4_A",   "Ic5_A",   "c_f",         "c_h",     "alpha_cmd_deg"};
  return columns;
}

struct Frames::Impl {
  scenario::Scenario scenario;
  model::RobotGeometry geometry;
  std::vector<std::size_t> trace_index;  // TraceColumns() -> row
  std::size_t x = 0, y = 0, heading = 0, q1 = 0, q2 = 0;
  bool bound = false;  // BindColumns called
  std::optional<model::Shape> tank;
  std::vector<model::Shape> obstacles;
  double skin_m = 0.0;  // 0: contact stop (a touch is a crossing)
  nlohmann::json header;
};

Frames::Frames(const scenario::Scenario& s, const std::vector<std::string>& columns,
               const std::string& source)
    : Frames(s) {
  BindColumns(columns, source);
}

void Frames::BindColumns(const std::vector<std::string>& columns, const std::string& source) {
  Impl& m = *impl_;
  m.trace_index.clear();
  auto index = [&](const std::string& name) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    if (it == columns.end())
      throw InputError(source + ": no column '" + name +
                       "' (a run's time series has it; was the file written by efish run?)");
    return static_cast<std::size_t>(it - columns.begin());
  };
  for (const std::string& c : TraceColumns()) m.trace_index.push_back(index(c));
  m.x = index("x_m");
  m.y = index("y_m");
  m.heading = index("heading_deg");
  m.q1 = index("q1_deg");
  m.q2 = index("q2_deg");
  m.bound = true;
}

Frames::Frames(const scenario::Scenario& s) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.scenario = s;
  m.geometry = scenario::RobotGeometryOf(s);

  // The shapes the body can touch, as the swimming part sees them (lib/sim/src/parts.cpp).
  const model::Scene scene = scenario::SceneOf(s);
  m.tank = scene.tank;
  const double z0 = scenario::AxisHeightOf(s) - 0.5 * m.geometry.height_m;
  for (model::NamedShape& body : scene.SectionsBetween(z0, z0 + m.geometry.height_m))
    m.obstacles.push_back(std::move(body.shape));
  if (s.simulation.contact == scenario::ContactMode::kSlide)
    m.skin_m = s.simulation.contact_forces.skin_m;

  // The scene as the scenario's electric model draws it (scene.json).
  nlohmann::json outlines = nlohmann::json::array();
  for (const electric::SceneOutline& o : scenario::ElectricModelOf(s, /*dense=*/true)->Outlines()) {
    nlohmann::json v = nlohmann::json::array();
    for (const Vec2& p : o.vertices_m) {
      v.push_back(Round(p.x(), 1e-5));
      v.push_back(Round(p.y(), 1e-5));
    }
    outlines.push_back({{"name", o.name}, {"tank", o.tank}, {"vertices_m", v}});
  }
  nlohmann::json spheres = nlohmann::json::array();
  for (const scenario::ObjectOptions& o : s.objects) {
    if (o.shape == scenario::ObjectShape::kSphere && o.center_m.z)
      spheres.push_back({{"name", o.name},
                         {"center_m", {o.center_m.xy.x(), o.center_m.xy.y(), *o.center_m.z}},
                         {"radius_m", o.radius_m}});
  }
  for (const scenario::ElectrodeBodyOptions& e : s.electric.electrodes) {
    if (e.center_m.z)
      spheres.push_back({{"name", e.name},
                         {"center_m", {e.center_m.xy.x(), e.center_m.xy.y(), *e.center_m.z}},
                         {"radius_m", e.radius_m},
                         {"electrode", true}});
  }
  nlohmann::json electrodes = nlohmann::json::array();
  for (std::size_t i = 0; i < m.geometry.electrodes.size(); ++i)
    electrodes.push_back({{"name", "e" + std::to_string(i + 1)},
                          {"potential_V", m.geometry.electrodes[i].potential_V}});
  m.header = {{"name", s.name},
              {"model", ToString(s.electric.model)},
              {"scene", outlines},
              {"electrodes", electrodes},
              {"traces", TraceColumns()},
              {"contact_mode", m.skin_m > 0 ? "slide" : "stop"},
              {"view3d",
               {{"water_depth_m", s.tank.depth_m},
                {"robot_axis_m", scenario::AxisHeightOf(s)},
                {"robot_height_m", m.geometry.height_m},
                {"spheres", spheres}}}};
}

Frames::~Frames() = default;
Frames::Frames(Frames&&) noexcept = default;

nlohmann::json Frames::Header() const {
  return impl_->header;
}

bool Frames::Uses(std::size_t column) const {
  const Impl& m = *impl_;
  return column == m.q1 || column == m.q2 ||
         std::find(m.trace_index.begin(), m.trace_index.end(), column) != m.trace_index.end();
}

std::vector<double> Frames::Traces(std::span<const double> row) const {
  if (!impl_->bound) throw std::logic_error("viewer::Frames: columns not bound");
  std::vector<double> v;
  v.reserve(impl_->trace_index.size());
  for (std::size_t i : impl_->trace_index) v.push_back(row[i]);
  return v;
}

Frames::Frame Frames::Outline(std::span<const double> row) const {
  if (!impl_->bound) throw std::logic_error("viewer::Frames: columns not bound");
  const Impl& m = *impl_;
  constexpr double kDeg = M_PI / 180.0;
  const Pose2 nose{Vec2(row[m.x], row[m.y]), row[m.heading] * kDeg};
  const TaggedPolygon poly =
      model::RobotOutline(m.geometry, nose, {row[m.q1] * kDeg, row[m.q2] * kDeg});
  Frame f;
  f.outline.reserve(2 * poly.vertices.size());
  for (const Vec2& p : poly.vertices) {
    f.outline.push_back(Round(p.x(), 1e-4));
    f.outline.push_back(Round(p.y(), 1e-4));
  }
  for (int tag : poly.tags) f.tags.push_back(static_cast<char>('0' + std::clamp(tag, 0, 9)));
  // Touching, as the swimming part counts it: across a shape or (slide) within its skin.
  auto touches = [&](const model::Shape& shape) {
    if (shape.Crosses(poly.vertices)) return true;
    if (m.skin_m <= 0) return false;
    for (const Vec2& p : poly.vertices)
      if (shape.DistanceToBoundary(p) < m.skin_m) return true;
    return false;
  };
  f.contact =
      (m.tank && touches(*m.tank)) || std::any_of(m.obstacles.begin(), m.obstacles.end(), touches);
  return f;
}

nlohmann::json LoadField(const std::filesystem::path& csv) {
  const CsvData d = ParseCsv(ReadTextFile(csv), csv.string());
  const std::size_t ix = d.Column("x_m", csv.string()), iy = d.Column("y_m", csv.string()),
                    ip = d.Column("phi_V", csv.string()), iex = d.Column("Ex_V_m", csv.string()),
                    iey = d.Column("Ey_V_m", csv.string());
  std::vector<double> xs, ys, phi, e;
  const std::string src = csv.string();
  for (std::size_t r = 0; r < d.cells.size(); ++r) {
    xs.push_back(Cell(d, r, ix, src));
    ys.push_back(Cell(d, r, iy, src));
    phi.push_back(Cell(d, r, ip, src, true));
    e.push_back(std::hypot(Cell(d, r, iex, src, true), Cell(d, r, iey, src, true)));
  }
  // The grid (field_map.cpp writes x fastest): nx distinct x before y changes.
  std::size_t nx = 0;
  while (nx < ys.size() && ys[nx] == ys[0]) ++nx;
  if (xs.size() < 4 || nx < 2 || xs.size() % nx != 0 || xs.size() / nx < 2)
    throw InputError(csv.string() + ": not a field grid of efish currents --field (x_m varying " +
                     "fastest, at least 2 x 2 points)");
  const std::size_t ny = xs.size() / nx;
  for (std::size_t j = 0; j < ny; ++j)
    for (std::size_t i = 0; i < nx; ++i)
      if (xs[j * nx + i] != xs[i] || ys[j * nx + i] != ys[j * nx])
        throw InputError(csv.string() + ": line " + std::to_string(d.line_numbers[j * nx + i]) +
                         ": not on the grid of the first rows (x_m varying fastest)");
  auto finite = [](std::vector<double>& v) {
    nlohmann::json out = nlohmann::json::array();
    for (double x : v) out.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json());
    return out;
  };
  return {{"nx", nx},         {"ny", ny},        {"x0", xs.front()},     {"x1", xs[nx - 1]},
          {"y0", ys.front()}, {"y1", ys.back()}, {"phi_V", finite(phi)}, {"E_V_m", finite(e)}};
}

nlohmann::json LoadRun(const std::filesystem::path& dir, const std::filesystem::path& field_csv) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw InputError(dir.string() + ": not a folder (efish view takes a run's output folder)");
  for (const char* f : {"summary.json", "timeseries.csv", "scenario.resolved.yaml"}) {
    if (!std::filesystem::is_regular_file(dir / f, ec))
      throw InputError(dir.string() + ": not a run's folder: no " + f +
                       " (efish run or efish serve swim write one)");
  }
  nlohmann::json summary = ReadJsonFile(dir / "summary.json");
  if (!summary.is_object() || !summary.contains("end_reason"))
    throw InputError((dir / "summary.json").string() + ": not a run's summary (no end_reason)");
  const scenario::Scenario s = scenario::LoadScenario(dir / "scenario.resolved.yaml", {});
  const std::string series_path = (dir / "timeseries.csv").string();
  const CsvData d = ParseCsv(ReadTextFile(dir / "timeseries.csv"), series_path);
  if (d.cells.empty()) throw InputError(series_path + ": no rows (the run recorded no tick)");
  const Frames frames(s, d.columns, series_path);

  nlohmann::json out = frames.Header();
  out["summary"] = std::move(summary);
  const std::vector<std::string>& names = TraceColumns();
  std::vector<nlohmann::json> traces(names.size(), nlohmann::json::array());
  nlohmann::json outlines = nlohmann::json::array(), tags = nlohmann::json::array(),
                 contact = nlohmann::json::array();
  std::vector<double> row(d.columns.size()), times;
  double t_last = -std::numeric_limits<double>::infinity();
  for (std::size_t r = 0; r < d.cells.size(); ++r) {
    for (std::size_t c = 0; c < row.size(); ++c)  // the drawn columns must be finite
      row[c] = Cell(d, r, c, series_path, !frames.Uses(c));
    if (!(row[0] > t_last))
      throw InputError(series_path + ": line " + std::to_string(d.line_numbers[r]) +
                       ": t_s does not increase");
    t_last = row[0];
    times.push_back(row[0]);
    const std::vector<double> v = frames.Traces(row);
    for (std::size_t i = 0; i < v.size(); ++i) traces[i].push_back(v[i]);
    Frames::Frame f = frames.Outline(row);
    outlines.push_back(std::move(f.outline));
    tags.push_back(std::move(f.tags));
    contact.push_back(f.contact ? 1 : 0);
  }
  // The ticks the run counted as contacts, where its summary lists them (a brush between two
  // ticks counts at the next: the outline alone would not show it); older runs: the outline's.
  if (const auto it = out["summary"].find("contact_times_s"); it != out["summary"].end()) {
    std::vector<double> touched;
    const bool list = it->is_array();
    for (std::size_t k = 0; list && k < it->size(); ++k) {
      if (!(*it)[k].is_number() || (!touched.empty() && (*it)[k].get<double>() <= touched.back()))
        break;
      touched.push_back((*it)[k].get<double>());
    }
    if (!list || touched.size() != it->size())
      throw InputError((dir / "summary.json").string() +
                       ": contact_times_s: expected a list of increasing times [s]");
    std::size_t k = 0;  // both lists increase: one pass
    for (std::size_t r = 0; r < times.size(); ++r) {
      while (k < touched.size() && touched[k] < times[r] - 1e-6) ++k;
      contact[r] = k < touched.size() && std::abs(touched[k] - times[r]) <= 1e-6 ? 1 : 0;
    }
  }
  nlohmann::json series;
  for (std::size_t i = 0; i < names.size(); ++i) series[names[i]] = std::move(traces[i]);
  out["series"] = std::move(series);
  out["outlines"] = std::move(outlines);
  out["tags"] = std::move(tags);
  out["contact"] = std::move(contact);
  out["field"] = field_csv.empty() ? nlohmann::json() : LoadField(field_csv);
  return out;
}

}  // namespace efish::viewer
