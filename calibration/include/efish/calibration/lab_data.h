// Lab data for calibration (docs/calibration.md): one CSV row per measured electrode current.
// Columns (all required unless marked optional):
//   config            configuration id (rows with the same id share one geometry)
//   tank_width_m, tank_height_m     rectangular insulating tank centred at the origin
//   robot_x_m, robot_y_m, robot_heading_deg, q1_deg, q2_deg   the robot's nose pose and joints
//   object_shape      none | circle
//   object_x_m, object_y_m, object_radius_m   (ignored when none)
//   object_class      insulating | conducting
//   electrode         e1 .. e5
//   head_V, tail_V    potentials of the measurement (e1-e3) and discharge (e4, e5) electrodes
//   current, current_unit   the measured current into the electrode, unit A | mA | uA | nA
//   current_std       optional: its standard deviation, same unit
// Optional 3-D columns (absent or empty: the defaults; the 2-D model ignores them):
//   water_depth_m          the water's depth (default 0.3)
//   robot_axis_height_m    the robot's axis above the floor (default: half the depth)
//   object_z_m             a sphere's centre above the floor (object_shape sphere only)
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace efish::calibration {

struct Configuration {
  std::string id;
  double tank_width_m = 2.0, tank_height_m = 1.5;
  double robot_x_m = 0, robot_y_m = 0, robot_heading_deg = 0, q1_deg = 0, q2_deg = 0;
  bool has_object = false;
  double object_x_m = 0, object_y_m = 0, object_radius_m = 0;
  bool object_conducting = false;
  double head_V = -5.0, tail_V = 5.0;
  double water_depth_m = 0.3;
  std::optional<double> robot_axis_height_m;  ///< absent: half the depth
  std::optional<double> object_z_m;           ///< set: the object is a sphere (3-D model only)
};

struct Measurement {
  int config = 0;        ///< index into LabData::configurations
  int electrode = 0;     ///< 0..4
  double current_A = 0;  ///< measured current into the electrode [A]
  double std_A = 0;      ///< its standard deviation [A] (0: not given)
  int line = 0;          ///< source line
};

struct LabData {
  std::vector<Configuration> configurations;
  std::vector<Measurement> measurements;
  std::string source;  ///< the file it was read from (for messages; empty: made in memory)
};

/// Strict parse: a missing column, an unknown unit or class, a NaN, a value out of place or a
/// duplicate (config, electrode) row is an InputError naming the file and the line.
LabData ParseLabData(const std::string& text, const std::string& source);
LabData LoadLabData(const std::filesystem::path& path);
void SaveLabData(const LabData& data, const std::filesystem::path& path);

}  // namespace efish::calibration
