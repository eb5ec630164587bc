// The scenario file (YAML, schema_version 1): water, tank, objects, robot, electric and
// simulation options. docs/scenario.md documents every key; `efish run` writes the resolved
// scenario (all defaults visible) beside its outputs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "efish/core/types.h"
#include "efish/sim/schema.h"

namespace efish {

inline constexpr int kScenarioSchemaVersion = 1;

struct WaterOptions {
  double conductivity_S_m = 0.04;          ///< gamma [S/m]
  double density_kg_m3 = 1000.0;           ///< rho [kg/m^3]
  double kinematic_viscosity_m2_s = 1e-6;  ///< nu [m^2/s]

  template <class V>
  void Visit(V& v) {
    v("conductivity_S_m", conductivity_S_m, schema::Positive());
    v("density_kg_m3", density_kg_m3, schema::Positive());
    v("kinematic_viscosity_m2_s", kinematic_viscosity_m2_s, schema::Positive());
  }
};

enum class TankShape { kRectangle, kPolygon, kNone };
inline const schema::EnumTable<TankShape> kTankShapes = {{"rectangle", TankShape::kRectangle},
                                                         {"polygon", TankShape::kPolygon},
                                                         {"none", TankShape::kNone}};

/// The insulating tank. `none` means unbounded water.
struct TankOptions {
  TankShape shape = TankShape::kRectangle;
  Vec2 center_m = Vec2::Zero();  ///< rectangle centre [m]
  Vec2 size_m = Vec2(2.0, 1.5);  ///< rectangle extent along x and y [m]
  std::vector<Vec2> vertices_m;  ///< polygon vertices [m] (either orientation)

  template <class V>
  void Visit(V& v) {
    v.Enum("shape", shape, kTankShapes);
    v("center_m", center_m);
    v("size_m", size_m, schema::Positive());
    v("vertices_m", vertices_m);
  }
};

enum class ObjectShape { kCircle, kRectangle, kPolygon };
inline const schema::EnumTable<ObjectShape> kObjectShapes = {{"circle", ObjectShape::kCircle},
                                                             {"rectangle", ObjectShape::kRectangle},
                                                             {"polygon", ObjectShape::kPolygon}};

enum class Material { kInsulating, kConducting, kConductive };
inline const schema::EnumTable<Material> kMaterials = {{"insulating", Material::kInsulating},
                                                       {"conducting", Material::kConducting},
                                                       {"conductive", Material::kConductive}};

/// A fixed object in the tank. `conducting` = perfect conductor at a floating potential;
/// `conductive` = finite conductivity `conductivity_S_m`.
struct ObjectOptions {
  std::string name = "object";
  ObjectShape shape = ObjectShape::kCircle;
  Vec2 center_m = Vec2::Zero();
  double radius_m = 0.05;        ///< circle
  Vec2 size_m = Vec2(0.1, 0.1);  ///< rectangle extent (before rotation)
  double angle_deg = 0.0;        ///< rectangle rotation, counter-clockwise
  std::vector<Vec2> vertices_m;  ///< polygon (absolute coordinates)
  Material material = Material::kInsulating;
  double conductivity_S_m = 0.0;  ///< only for `conductive`

  template <class V>
  void Visit(V& v) {
    v("name", name);
    v.Enum("shape", shape, kObjectShapes);
    v("center_m", center_m);
    v("radius_m", radius_m, schema::Positive());
    v("size_m", size_m, schema::Positive());
    v("angle_deg", angle_deg);
    v("vertices_m", vertices_m);
    v.Enum("material", material, kMaterials);
    v("conductivity_S_m", conductivity_S_m, schema::NonNegative());
  }
};

/// CPG parameters of the gait (paper II.B.1).
struct GaitOptions {
  double amplitude_deg = 25.0;  ///< A
  double frequency_hz = 0.8;    ///< nu
  double wave_number = 0.5;     ///< k, waves along the body
  double curvature_deg = 0.0;   ///< alpha, average body curvature per joint

  template <class V>
  void Visit(V& v) {
    v("amplitude_deg", amplitude_deg, schema::Range(0.0, 90.0));
    v("frequency_hz", frequency_hz, schema::Positive());
    v("wave_number", wave_number, schema::Range(-10.0, 10.0));
    v("curvature_deg", curvature_deg, schema::Range(-90.0, 90.0));
  }
};

struct StartOptions {
  Vec2 position_m = Vec2(-0.6, 0.0);  ///< head frame origin (nose) [m]
  double heading_deg = 0.0;           ///< swimming direction, counter-clockwise from +x

  template <class V>
  void Visit(V& v) {
    v("position_m", position_m);
    v("heading_deg", heading_deg);
  }
};

struct RobotOptions {
  bool present = true;  ///< false: no robot (e.g. free-standing electrodes only)
  StartOptions start;
  std::vector<double> joints_deg = {0.0, 0.0};  ///< initial joint angles q1, q2
  GaitOptions gait;

  template <class V>
  void Visit(V& v) {
    v("present", present);
    v("start", start);
    v("joints_deg", joints_deg, schema::Range(-90.0, 90.0));
    v("gait", gait);
  }
};

/// A free-standing circular electrode (a body at an imposed potential), e.g. for calibration
/// set-ups or analytic checks without the robot.
struct ElectrodeBodyOptions {
  std::string name = "electrode";
  Vec2 center_m = Vec2::Zero();
  double radius_m = 0.0075;
  double potential_V = 0.0;

  template <class V>
  void Visit(V& v) {
    v("name", name);
    v("center_m", center_m);
    v("radius_m", radius_m, schema::Positive());
    v("potential_V", potential_V);
  }
};

struct ElectricOptions {
  double eta_m = 0.0165;                         ///< 2-D/3-D coefficient eta [m] (paper: 16.5 mm)
  double rate_hz = 20.0;                         ///< electric solves per second of simulated time
  double element_size_m = 0.01;                  ///< target element length on walls and objects [m]
  double robot_element_size_m = 0.004;           ///< target element length on the robot skin [m]
  std::vector<ElectrodeBodyOptions> electrodes;  ///< free-standing electrodes (besides the robot's)

  template <class V>
  void Visit(V& v) {
    v("eta_m", eta_m, schema::Positive());
    v("rate_hz", rate_hz, schema::Positive());
    v("element_size_m", element_size_m, schema::Positive());
    v("robot_element_size_m", robot_element_size_m, schema::Positive());
    v("electrodes", electrodes);
  }
};

struct SimulationOptions {
  double duration_s = 60.0;  ///< simulated time [s]
  double dt_s = 1e-3;        ///< dynamics step [s]

  template <class V>
  void Visit(V& v) {
    v("duration_s", duration_s, schema::Positive());
    v("dt_s", dt_s, schema::Range(1e-6, 0.1));
  }
};

struct Scenario {
  int schema_version = kScenarioSchemaVersion;
  std::string name = "scenario";
  WaterOptions water;
  TankOptions tank;
  std::vector<ObjectOptions> objects;
  RobotOptions robot;
  ElectricOptions electric;
  SimulationOptions simulation;

  template <class V>
  void Visit(V& v) {
    v("schema_version", schema_version, schema::Range(1, 1).Required());
    v("name", name);
    v("water", water);
    v("tank", tank);
    v("objects", objects);
    v("robot", robot);
    v("electric", electric);
    v("simulation", simulation);
  }
};

/// Parses scenario text; `source` names it in messages. `overrides` are `key.path=value`
/// assignments applied before validation. Throws InputError with one clear line.
Scenario ParseScenario(const std::string& text, const std::string& source,
                       const std::vector<std::string>& overrides = {});

/// Reads and parses a scenario file.
Scenario LoadScenario(const std::filesystem::path& path,
                      const std::vector<std::string>& overrides = {});

/// The fully resolved scenario as YAML text (every default visible).
std::string ScenarioToYaml(const Scenario& scenario);

}  // namespace efish
