#include "efish/calibration/lab_data.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/core/types.h"
#include "efish/model/robot_geometry.h"

namespace efish::calibration {

namespace {

std::string Shortest(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

double UnitFactor(const std::string& unit, const std::string& where) {
  if (unit == "A") return 1.0;
  if (unit == "mA") return 1e-3;
  if (unit == "uA") return 1e-6;
  if (unit == "nA") return 1e-9;
  throw InputError(where + ": unknown current unit '" + unit + "' (expected A, mA, uA or nA)");
}

std::string Optional(const std::optional<double>& x) {
  if (!x) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", *x);
  return buf;
}

}  // namespace

LabData ParseLabData(const std::string& text, const std::string& source) {
  const CsvData d = ParseCsv(text, source);
  const char* required[] = {"config",       "tank_width_m",      "tank_height_m", "robot_x_m",
                            "robot_y_m",    "robot_heading_deg", "q1_deg",        "q2_deg",
                            "object_shape", "object_x_m",        "object_y_m",    "object_radius_m",
                            "object_class", "electrode",         "head_V",        "tail_V",
                            "current",      "current_unit"};
  std::map<std::string, std::size_t> col;
  for (const char* c : required) col[c] = d.Column(c, source);
  const bool has_std =
      std::find(d.columns.begin(), d.columns.end(), "current_std") != d.columns.end();
  if (has_std) col["current_std"] = d.Column("current_std", source);
  auto has = [&](const char* name) {
    return std::find(d.columns.begin(), d.columns.end(), name) != d.columns.end();
  };
  const char* optional[] = {"current_std", "water_depth_m", "robot_axis_height_m", "object_z_m"};
  for (const char* c : optional)
    if (has(c)) col[c] = d.Column(c, source);
  // A column the format does not have is a misspelling (current_sd), not something to ignore.
  for (const std::string& c : d.columns) {
    if (col.count(c)) continue;
    std::string known;
    for (const char* k : required) known += std::string(known.empty() ? "" : ", ") + k;
    for (const char* k : optional) known += std::string(", ") + k;
    throw InputError(source + ": column '" + c + "' is not a column of the lab format (" + known +
                     ")");
  }

  LabData out;
  out.source = source;
  std::map<std::string, int> config_index;
  std::set<std::pair<int, int>> seen;
  for (std::size_t r = 0; r < d.cells.size(); ++r) {
    const std::string where = source + ":" + std::to_string(d.line_numbers[r]);
    auto cell = [&](const char* name) -> const std::string& { return d.cells[r][col.at(name)]; };
    auto number = [&](const char* name) {
      const std::string& c = cell(name);
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      if (c.empty() || *end != '\0' || !std::isfinite(v)) {
        throw InputError(where + ": column " + name + ": expected a finite number, got '" + c +
                         "'");
      }
      return v;
    };
    Configuration c;
    c.id = cell("config");
    if (c.id.empty()) throw InputError(where + ": column config: empty id");
    c.tank_width_m = number("tank_width_m");
    c.tank_height_m = number("tank_height_m");
    if (!(c.tank_width_m > 0 && c.tank_height_m > 0))
      throw InputError(where + ": the tank size must be positive");
    c.robot_x_m = number("robot_x_m");
    c.robot_y_m = number("robot_y_m");
    c.robot_heading_deg = number("robot_heading_deg");
    c.q1_deg = number("q1_deg");
    c.q2_deg = number("q2_deg");
    if (const std::string why = model::JointRangeProblem({DegToRad(c.q1_deg), DegToRad(c.q2_deg)});
        !why.empty())
      throw InputError(where + ": q1_deg, q2_deg: " + why);
    // The optional 3-D columns: empty or absent cells keep the defaults.
    auto given = [&](const char* name) { return col.count(name) && !cell(name).empty(); };
    if (given("water_depth_m")) {
      c.water_depth_m = number("water_depth_m");
      if (!(c.water_depth_m > 0)) throw InputError(where + ": water_depth_m must be positive");
    }
    if (given("robot_axis_height_m")) {
      c.robot_axis_height_m = number("robot_axis_height_m");
      if (!(*c.robot_axis_height_m > 0 && *c.robot_axis_height_m < c.water_depth_m))
        throw InputError(where +
                         ": robot_axis_height_m must lie between the floor and the "
                         "water's surface (0 < h < water_depth_m)");
    }
    const std::string shape = cell("object_shape");
    if (shape == "sphere") {
      if (!given("object_z_m"))
        throw InputError(where + ": object_shape sphere needs column object_z_m");
      c.object_z_m = number("object_z_m");
    } else if (given("object_z_m")) {
      throw InputError(where + ": object_z_m is for object_shape sphere only (got '" + shape +
                       "')");
    }
    if (shape == "circle" || shape == "sphere") {
      c.has_object = true;
      c.object_x_m = number("object_x_m");
      c.object_y_m = number("object_y_m");
      c.object_radius_m = number("object_radius_m");
      if (!(c.object_radius_m > 0)) throw InputError(where + ": object_radius_m must be positive");
      const std::string cls = cell("object_class");
      if (cls != "insulating" && cls != "conducting") {
        throw InputError(where + ": unknown object_class '" + cls +
                         "' (expected insulating or conducting)");
      }
      c.object_conducting = cls == "conducting";
      if (c.object_z_m && !(*c.object_z_m - c.object_radius_m > 0 &&
                            *c.object_z_m + c.object_radius_m < c.water_depth_m))
        throw InputError(where +
                         ": the sphere (object_z_m, object_radius_m) must lie in the "
                         "water, between the floor and water_depth_m");
    } else if (shape != "none") {
      throw InputError(where + ": unknown object_shape '" + shape +
                       "' (expected none, circle or sphere)");
    }
    c.head_V = number("head_V");
    c.tail_V = number("tail_V");
    if (c.head_V == c.tail_V)
      throw InputError(where + ": head_V = tail_V = " + Shortest(c.head_V) +
                       " V: no current flows between the robot's electrodes, so the row says "
                       "nothing of eta, the gains or the contact terms");
    const std::string e = cell("electrode");
    if (e.size() != 2 || e[0] != 'e' || e[1] < '1' || e[1] > '5') {
      throw InputError(where + ": unknown electrode '" + e + "' (expected e1 .. e5)");
    }
    auto [it, inserted] = config_index.emplace(c.id, static_cast<int>(out.configurations.size()));
    if (inserted) {
      out.configurations.push_back(c);
    } else {
      const Configuration& k = out.configurations[it->second];
      if (k.tank_width_m != c.tank_width_m || k.tank_height_m != c.tank_height_m ||
          k.robot_x_m != c.robot_x_m || k.robot_y_m != c.robot_y_m ||
          k.robot_heading_deg != c.robot_heading_deg || k.q1_deg != c.q1_deg ||
          k.q2_deg != c.q2_deg || k.has_object != c.has_object || k.object_x_m != c.object_x_m ||
          k.object_y_m != c.object_y_m || k.object_radius_m != c.object_radius_m ||
          k.object_conducting != c.object_conducting || k.head_V != c.head_V ||
          k.tail_V != c.tail_V || k.water_depth_m != c.water_depth_m ||
          k.robot_axis_height_m != c.robot_axis_height_m || k.object_z_m != c.object_z_m) {
        throw InputError(where + ": config '" + c.id +
                         "' was given a different geometry on an earlier line");
      }
    }
    Measurement m;
    m.config = it->second;
    m.electrode = e[1] - '1';
    m.line = d.line_numbers[r];
    const double f = UnitFactor(cell("current_unit"), where);
    m.current_A = number("current") * f;
    if (has_std && !cell("current_std").empty()) {
      m.std_A = number("current_std") * f;
      if (!(m.std_A > 0))
        throw InputError(
            where + ": current_std must be positive, got " + cell("current_std") + " " +
            cell("current_unit") +
            (number("current_std") > 0 ? " (0 in amperes: below the smallest number)" : ""));
    }
    if (!seen.insert({m.config, m.electrode}).second) {
      throw InputError(where + ": duplicate row for config '" + c.id + "' electrode " + e);
    }
    out.measurements.push_back(m);
  }
  if (out.measurements.empty()) throw InputError(source + ": no measurements");
  return out;
}

LabData LoadLabData(const std::filesystem::path& path) {
  return ParseLabData(ReadTextFile(path), path.string());
}

void SaveLabData(const LabData& data, const std::filesystem::path& path) {
  std::string s =
      "config,tank_width_m,tank_height_m,robot_x_m,robot_y_m,robot_heading_deg,q1_deg,q2_deg,"
      "object_shape,"
      "object_x_m,object_y_m,object_radius_m,object_class,electrode,head_V,tail_V,current,current_"
      "unit,"
      "current_std,water_depth_m,robot_axis_height_m,object_z_m\n";
  char buf[800];
  for (const Measurement& m : data.measurements) {
    const Configuration& c = data.configurations[m.config];
    char std_text[40] = "";
    if (m.std_A > 0) std::snprintf(std_text, sizeof std_text, "%.17g", m.std_A * 1e6);
    std::snprintf(buf, sizeof buf,
                  "%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%s,%.17g,%.17g,%.17g,%s,e%d,%.17g,%"
                  ".17g,%.17g,uA,%s,%.17g,%s,%s\n",
                  c.id.c_str(), c.tank_width_m, c.tank_height_m, c.robot_x_m, c.robot_y_m,
                  c.robot_heading_deg, c.q1_deg, c.q2_deg,
                  !c.has_object  ? "none"
                  : c.object_z_m ? "sphere"
                                 : "circle",
                  c.object_x_m, c.object_y_m, c.object_radius_m,
                  c.object_conducting ? "conducting" : "insulating", m.electrode + 1, c.head_V,
                  c.tail_V, m.current_A * 1e6, std_text, c.water_depth_m,
                  Optional(c.robot_axis_height_m).c_str(), Optional(c.object_z_m).c_str());
    s += buf;
  }
  WriteFileAtomic(path, s);
}

}  // namespace efish::calibration
