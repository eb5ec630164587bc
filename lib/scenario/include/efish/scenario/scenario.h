// The scenario file (YAML, schema_version 1): water, tank, objects, robot, electric and
// simulation options. docs/scenario.md documents every key; `efish run` writes the resolved
// scenario (all defaults visible) beside its outputs.
#pragma once

#include <cmath>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "efish/config/schema.h"
#include "efish/contact/contact.h"
#include "efish/control/cpg.h"
#include "efish/control/pd.h"
#include "efish/control/sensing.h"
#include "efish/control/sensorimotor.h"
#include "efish/core/types.h"
#include "efish/electric/meshing.h"
#include "efish/hydro/fluid.h"
#include "efish/model/robot_geometry.h"
#include "efish/model/scene.h"

namespace efish::scenario {

inline constexpr int kScenarioSchemaVersion = 1;

struct WaterOptions {
  double conductivity_S_m = model::kWaterConductivity_S_m;  ///< gamma [S/m]
  double density_kg_m3 = 1000.0;                            ///< rho [kg/m^3]
  double kinematic_viscosity_m2_s = 1e-6;                   ///< nu [m^2/s]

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
  double depth_m = 0.3;          ///< water depth (3-D model: floor at z = 0, surface at depth)

  template <class V>
  void Visit(V& v) {
    v.Enum("shape", shape, kTankShapes);
    v("center_m", center_m);
    v("size_m", size_m, schema::Positive());
    v("vertices_m", vertices_m);
    v("depth_m", depth_m, schema::Positive());
  }
};

enum class ObjectShape { kCircle, kRectangle, kPolygon, kSphere, kMesh };
inline const schema::EnumTable<ObjectShape> kObjectShapes = {{"circle", ObjectShape::kCircle},
                                                             {"rectangle", ObjectShape::kRectangle},
                                                             {"polygon", ObjectShape::kPolygon},
                                                             {"sphere", ObjectShape::kSphere},
                                                             {"mesh", ObjectShape::kMesh}};

inline const schema::EnumTable<model::Material> kMaterials = {
    {"insulating", model::Material::kInsulating},
    {"conducting", model::Material::kPerfectConductor},
    {"conductive", model::Material::kFiniteConductor}};

/// A fixed object in the tank. `conducting` = perfect conductor at a floating potential;
/// `conductive` = finite conductivity `conductivity_S_m`. Circles, rectangles and polygons are
/// vertical prisms through the whole water column (center_m [x, y]); a sphere (3-D model only)
/// has center_m [x, y, z], z its height above the floor. A mesh (3-D model only) is the closed
/// surface of physical group `mesh_group` in the Gmsh MSH 4.1 ASCII file `mesh_file` (relative to
/// the scenario's folder), its coordinates times `mesh_scale` plus center_m.
struct ObjectOptions {
  std::string name = "object";
  ObjectShape shape = ObjectShape::kCircle;
  schema::Point center_m;
  double radius_m = 0.05;        ///< circle, sphere
  Vec2 size_m = Vec2(0.1, 0.1);  ///< rectangle extent (before rotation)
  double angle_deg = 0.0;        ///< rectangle rotation, counter-clockwise
  std::vector<Vec2> vertices_m;  ///< polygon (absolute coordinates)
  model::Material material = model::Material::kInsulating;
  double conductivity_S_m = 0.0;  ///< only for `conductive`
  std::string mesh_file;          ///< mesh
  std::string mesh_group;         ///< mesh
  double mesh_scale = 1.0;        ///< mesh: the file's length unit [m]

  template <class V>
  void Visit(V& v) {
    v("name", name);
    v.Enum("shape", shape, kObjectShapes);
    v("mesh_file", mesh_file);
    v("mesh_group", mesh_group);
    v("mesh_scale", mesh_scale, schema::Positive());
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
  double amplitude_deg = control::kPaperAmplitudeDeg;  ///< A
  double frequency_hz = control::kPaperFrequencyHz;    ///< nu
  double wave_number = control::kPaperWaveNumber;      ///< k, waves along the body
  double curvature_deg = 0.0;                          ///< alpha, average body curvature per joint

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
  /// 3-D model: the body axis's height above the floor [m]; absent: half the water's depth.
  std::optional<double> depth_m;

  template <class V>
  void Visit(V& v) {
    v("position_m", position_m);
    v("heading_deg", heading_deg);
    v("depth_m", depth_m, schema::Positive());
  }
};

enum class ElectrodeSide { kLeft, kNose, kRight };
inline const schema::EnumTable<ElectrodeSide> kElectrodeSides = {{"left", ElectrodeSide::kLeft},
                                                                 {"nose", ElectrodeSide::kNose},
                                                                 {"right", ElectrodeSide::kRight}};

/// One electrode on the robot's skin (RobotGeometry's ElectrodeSpec as scenario keys).
struct RobotElectrodeOptions {
  double arclength_m = 0.0;  ///< centre, behind the nose along the backbone (ignored on the nose)
  double size_m = 0.015;     ///< length along the skin
  ElectrodeSide side = ElectrodeSide::kNose;
  double potential_V = -5.0;

  template <class V>
  void Visit(V& v) {
    v("arclength_m", arclength_m, schema::NonNegative());
    v("size_m", size_m, schema::Positive());
    v.Enum("side", side, kElectrodeSides);
    v("potential_V", potential_V);
  }
};

/// The default electrodes e1..e5 (RobotGeometry's).
std::vector<RobotElectrodeOptions> DefaultRobotElectrodes();

struct RobotOptions {
  bool present = true;  ///< false: no robot (e.g. free-standing electrodes only)
  /// The body's dimensions (its keys: model::RobotGeometry::Visit); its electrodes are not
  /// read from here but from `electrodes` below (RobotGeometryOf).
  model::RobotGeometry body;
  /// Exactly five: e1 left, e2 front, e3 right (the measurement electrodes the sensing reads as
  /// I1..I3), e4, e5 (the discharge electrodes on the fin).
  std::vector<RobotElectrodeOptions> electrodes = DefaultRobotElectrodes();
  StartOptions start;
  std::vector<double> joints_deg = {0.0, 0.0};  ///< initial joint angles q1, q2
  GaitOptions gait;

  template <class V>
  void Visit(V& v) {
    v("present", present);
    v("body", body);
    v("electrodes", electrodes);
    v("start", start);
    v("joints_deg", joints_deg, schema::Range(-90.0, 90.0));
    v("gait", gait);
  }
};

/// A free-standing electrode (a body at an imposed potential), e.g. for calibration set-ups or
/// analytic checks without the robot: a circle (a vertical cylinder) in 2-D, center_m [x, y]; a
/// sphere in 3-D, center_m [x, y, z].
struct ElectrodeBodyOptions {
  std::string name = "electrode";
  schema::Point center_m;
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

enum class ElectricModelKind { k2d, k3d };
inline const schema::EnumTable<ElectricModelKind> kElectricModels = {
    {"2d", ElectricModelKind::k2d}, {"3d", ElectricModelKind::k3d}};
/// The model's name as `electric.model` writes it (2d | 3d): what the outputs call it.
inline const char* ToString(ElectricModelKind kind) {
  return kind == ElectricModelKind::k3d ? "3d" : "2d";
}

/// How each electric step is solved (docs/bem.md): `reuse`, the scene factored once and a Schur
/// complement on the robot (the reference the fast step is tested against); `fast` (2-D only),
/// the same with the robot-scene blocks by expansions about a centre near the robot (~1e-14
/// apart); `auto`, fast in 2-D and the 3-D model's own reuse step in 3-D.
enum class ElectricStep { kAuto, kReuse, kFast };
inline const schema::EnumTable<ElectricStep> kElectricSteps = {
    {"auto", ElectricStep::kAuto}, {"reuse", ElectricStep::kReuse}, {"fast", ElectricStep::kFast}};

/// The 3-D robot's electrodes: hemispheres of their size as diameter (the Electro-AmphiBot's),
/// or flat square patches of the skin (for comparison with earlier results).
enum class Electrode3dShape { kHemisphere, kPatch };
inline const schema::EnumTable<Electrode3dShape> kElectrode3dShapes = {
    {"hemisphere", Electrode3dShape::kHemisphere}, {"patch", Electrode3dShape::kPatch}};

/// The 3-D robot's mesh (docs/bem3d.md "One robot mesh for every pose"): `remesh`, made from
/// the 2-D outline at every pose (the joints' outer side an arc about the axis); `bent`, one
/// triangulation of the straight robot bent smoothly over a zone about each joint, whose links'
/// own layers the compressed step keeps from step to step (faster; a smooth joint).
enum class Robot3dMesh { kRemesh, kBent };
inline const schema::EnumTable<Robot3dMesh> kRobot3dMeshes = {{"remesh", Robot3dMesh::kRemesh},
                                                              {"bent", Robot3dMesh::kBent}};

/// How the 3-D model solves (docs/bem3d.md): `compressed`, hierarchical matrices and GMRES at
/// every solve; `dense`, the dense LU (`efish currents`) or the step solver with the scene
/// factored once (a run): the reference paths.
enum class Solver3d { kCompressed, kDense };
inline const schema::EnumTable<Solver3d> kSolvers3d = {{"compressed", Solver3d::kCompressed},
                                                       {"dense", Solver3d::kDense}};

/// Element sizes and the solver of the 3-D model (`electric.mesh_3d`).
struct Mesh3dOptions {
  Electrode3dShape electrode_shape = Electrode3dShape::kHemisphere;
  Robot3dMesh robot_mesh = Robot3dMesh::kBent;
  double robot_element_size_m = 0.008;
  double electrode_element_size_m = 0.004;  ///< on the hemispherical electrodes and around them
  double tank_element_size_m = 0.12;
  double tank_focus_element_size_m = 0.03;  ///< the tank nearest the robot
  double object_element_size_m = 0.01;      ///< spheres, columns, free-standing electrodes
  Solver3d solver = Solver3d::kCompressed;
  double tolerance = 1e-6;  ///< the compressed solver's relative tolerance (ACA, recompression)
  /// The currents' relative accuracy the mesh is made for: every element size above is scaled by
  /// sqrt(accuracy / 0.01) (the currents converge as h^2), and curved surfaces get the rings
  /// this accuracy needs (docs/bem3d.md "Meshes"). In (0, 0.1).
  double accuracy = 0.01;
  /// The element sizes' scale for the accuracy.
  double SizeScale() const { return std::sqrt(accuracy / 0.01); }

  template <class V>
  void Visit(V& v) {
    v.Enum("electrode_shape", electrode_shape, kElectrode3dShapes);
    v.Enum("robot_mesh", robot_mesh, kRobot3dMeshes);
    // Above 10 % the sizes (x 3.2 and more) reach the robot's width: its mesher cannot place
    // the electrodes, and the estimate's second mesh (twice the accuracy) less so.
    v("accuracy", accuracy, schema::OpenRange(0.0, 0.1));
    v.Enum("solver", solver, kSolvers3d);
    v("tolerance", tolerance, schema::OpenRange(0.0, 1.0));
    v("robot_element_size_m", robot_element_size_m, schema::Positive());
    v("electrode_element_size_m", electrode_element_size_m, schema::Positive());
    v("tank_element_size_m", tank_element_size_m, schema::Positive());
    v("tank_focus_element_size_m", tank_focus_element_size_m, schema::Positive());
    v("object_element_size_m", object_element_size_m, schema::Positive());
  }
};

struct ElectricOptions {
  /// 2d: the robot as a prism of infinite height, currents per metre times eta; 3d: the robot's
  /// surface in a box tank of tank.depth_m, currents in amperes (docs/bem3d.md).
  ElectricModelKind model = ElectricModelKind::k2d;
  Mesh3dOptions mesh_3d;
  double eta_m = electric::kPaperEta_m;  ///< 2-D/3-D coefficient eta [m] (paper: 16.5 mm)
  double rate_hz = 20.0;                 ///< electric solves per second of simulated time
  electric::ElectricMeshing meshing;  ///< element sizes (keys element_size_m, robot_element_size_m)
  std::vector<ElectrodeBodyOptions> electrodes;  ///< free-standing electrodes (besides the robot's)
  /// 0: each electric solve is used at once (sequential). 1: the solve runs in a worker thread
  /// in parallel with the swimming integration and its currents reach the controller one
  /// electric period (1 / rate_hz) later.
  int pipeline_depth = 0;
  ElectricStep step = ElectricStep::kAuto;

  template <class V>
  void Visit(V& v) {
    v("eta_m", eta_m, schema::Positive());
    v("rate_hz", rate_hz, schema::Positive());
    meshing.Visit(v);
    v("electrodes", electrodes);
    v("pipeline_depth", pipeline_depth, schema::Range(0, 1));
    v.Enum("model", model, kElectricModels);
    v.Enum("step", step, kElectricSteps);
    v("mesh_3d", mesh_3d);
  }
};

/// What touching a wall or an object does (docs/contact.md): `stop` is the paper's (no contact
/// forces: the run ends at the first touch, as a body across a boundary has no electric
/// solution), `slide` makes walls and objects solid (penalty contact with friction) and the run
/// goes on, its currents solved at every tick.
enum class ContactMode { kStop, kSlide };
inline const schema::EnumTable<ContactMode> kContactModes = {{"stop", ContactMode::kStop},
                                                             {"slide", ContactMode::kSlide}};

struct SimulationOptions {
  double duration_s = 60.0;  ///< simulated time [s]
  double dt_s = 1e-3;        ///< dynamics step [s]
  ContactMode contact = ContactMode::kStop;
  contact::Options contact_forces;  ///< contact: slide (keys contact_stiffness_N_m2, ...)

  template <class V>
  void Visit(V& v) {
    v("duration_s", duration_s, schema::Positive());
    v("dt_s", dt_s, schema::Range(1e-6, 0.1));
    v.Enum("contact", contact, kContactModes);
    contact_forces.Visit(v);
  }
};

/// One step of an open-loop schedule: from t_s on, the given gait parameters (absent = unchanged).
struct ScheduleStep {
  double t_s = 0.0;
  std::optional<double> amplitude_deg, frequency_hz, wave_number, curvature_deg;

  template <class V>
  void Visit(V& v) {
    v("t_s", t_s, schema::NonNegative().Required());
    v("amplitude_deg", amplitude_deg, schema::Range(0.0, 90.0));
    v("frequency_hz", frequency_hz, schema::Positive());
    v("wave_number", wave_number, schema::Range(-10.0, 10.0));
    v("curvature_deg", curvature_deg, schema::Range(-90.0, 90.0));
  }
};

enum class ControlMode { kOpenLoop, kClosedLoop };
inline const schema::EnumTable<ControlMode> kControlModes = {
    {"open_loop", ControlMode::kOpenLoop}, {"closed_loop", ControlMode::kClosedLoop}};
/// Locomotion control and the sensorimotor loop (docs/control.md).
struct ControlOptions {
  ControlMode mode = ControlMode::kOpenLoop;
  std::vector<ScheduleStep> schedule;  ///< open loop: gait changes over time
  control::PdGains pd;                 ///< the joints' PD gains (keys kp, kd, max_torque_Nm)
  control::CpgOptions cpg;             ///< the CPG's rates (keys cpg_rate, cpg_coupling)
  bool correction = true;              ///< curvature correction with the free-space table
  std::string free_space_table;        ///< CSV; empty = built for the gait at the start of the run
  /// The avoidance law (keys beta_f, beta_h, beta_alpha, dead_zone, max_curvature_deg,
  /// front_term; docs/control.md).
  control::AvoidanceOptions avoidance;
  /// Reference of the front current in c_h: the corrected mean currents of the first full
  /// period (`start`), the free-space table at alpha = 0 (`free_space`), or the corrected mean
  /// currents one undulation period earlier (`lagged`: c_h then measures the change over the
  /// last period, a looming signal that walls behind or around do not bias).
  control::Baseline baseline = control::Baseline::kStart;
  /// 0: the paper's law at every tick. > 0: a turn, once started, keeps its direction (its sign
  /// is latched) and its last curvature for this many undulation periods after the signals fall
  /// back inside the dead zone (no left-right chatter in front of a wall).
  double hold_turn_periods = 0.0;

  template <class V>
  void Visit(V& v) {
    v.Enum("mode", mode, kControlModes);
    v("schedule", schedule);
    pd.Visit(v);
    cpg.Visit(v);
    v("correction", correction);
    v("free_space_table", free_space_table);
    avoidance.Visit(v);
    v.Enum("baseline", baseline, control::kBaselines);
    v("hold_turn_periods", hold_turn_periods, schema::Range(0.0, 100.0));
  }
};

enum class Clock { kLockstep, kRealtime };
inline const schema::EnumTable<Clock> kClocks = {{"lockstep", Clock::kLockstep},
                                                 {"realtime", Clock::kRealtime}};
enum class PeerLoss { kStop, kWait };
inline const schema::EnumTable<PeerLoss> kPeerLoss = {{"stop", PeerLoss::kStop},
                                                      {"wait", PeerLoss::kWait}};

/// The networked framework (`efish serve`, docs/protocol.md): where each service listens, the
/// clock, and what to do when a peer is lost.
struct NetworkOptions {
  std::string swim_endpoint = "tcp://127.0.0.1:5600";      ///< swim's command socket
  std::string electric_endpoint = "tcp://127.0.0.1:5601";  ///< the electric service
  std::string control_endpoint = "tcp://127.0.0.1:5602";   ///< the sensorimotor service
  /// Services bind loopback addresses only unless this is true.
  bool allow_remote = false;
  /// lockstep: as fast as possible, deterministic; realtime: paced to the wall clock.
  Clock clock = Clock::kLockstep;
  double timeout_s = 10.0;  ///< every receive waits at most this long
  /// How long the swimming service waits for the others to answer `hello` (they may start
  /// later and build their tables first).
  double startup_timeout_s = 120.0;
  /// stop: write the outputs and end the run; wait: keep asking until the peer is back.
  PeerLoss on_peer_loss = PeerLoss::kStop;
  std::int64_t max_message_bytes = 1048576;  ///< larger messages get a `too_large` error reply
  bool autostart = true;                     ///< false: the swimming service waits for `start`
  /// The swimming service refuses peers whose `scenario_digest` differs from its own (services
  /// started from different files or --set options) unless this is true.
  bool allow_other_scenarios = false;

  template <class V>
  void Visit(V& v) {
    v("swim_endpoint", swim_endpoint);
    v("electric_endpoint", electric_endpoint);
    v("control_endpoint", control_endpoint);
    v("allow_remote", allow_remote);
    v.Enum("clock", clock, kClocks);
    v("timeout_s", timeout_s, schema::Range(0.01, 3600.0));
    v("startup_timeout_s", startup_timeout_s, schema::Range(0.01, 3600.0));
    v.Enum("on_peer_loss", on_peer_loss, kPeerLoss);
    v("max_message_bytes", max_message_bytes, schema::Range(1024.0, 1073741824.0));
    v("autostart", autostart);
    v("allow_other_scenarios", allow_other_scenarios);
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
  hydro::Options hydro;  ///< fluid-force coefficients (docs/hydro.md; the density is the water's)
  ControlOptions control;
  SimulationOptions simulation;
  NetworkOptions network;

  template <class V>
  void Visit(V& v) {
    v("schema_version", schema_version, schema::Range(1, 1).Required());
    v("name", name);
    v("water", water);
    v("tank", tank);
    v("objects", objects);
    v("robot", robot);
    v("electric", electric);
    v("hydro", hydro);
    v("control", control);
    v("simulation", simulation);
    v("network", network);
  }
};

/// Parses scenario text; `source` names it in messages, and the files it names (a Gmsh body's
/// `mesh_file`) are relative to `source`'s folder. `overrides` are `key.path=value`
/// assignments applied before validation. Throws InputError with one clear line.
Scenario ParseScenario(const std::string& text, const std::string& source,
                       const std::vector<std::string>& overrides = {});

/// Reads and parses a scenario file.
Scenario LoadScenario(const std::filesystem::path& path,
                      const std::vector<std::string>& overrides = {});

/// The robot's start body must lie in the tank, clear of the objects: an InputError naming
/// `source` and robot.start.position_m otherwise (`efish run` and `efish currents`, at --check
/// too; the electric model checks the same when it is built, by the objects' names).
void CheckStartBody(const Scenario& scenario, const std::string& source);

/// The other electric model's keys, set away from their defaults, where the run solves with one
/// model only (`efish run`, `serve`, `currents`, `paper` and its studies, `sweep`, the Python
/// module's run and currents, at --check too): electric.mesh_3d.* in a 2-D run; electric.eta_m and
/// the 2-D mesh sizes in a 3-D run. An InputError naming `source` and the first such key. (Commands
/// that use both models, `efish eta` and the calibration, take both.)
void CheckModelKeys(const Scenario& scenario, const std::string& source);

/// What is wrong with the robot's body at nose pose `nose` and joint angles `q_rad` in the
/// scenario's scene, to follow "the robot's body ": "is not inside the tank (...)" or
/// "overlaps objects[0] ('A')"; empty when it lies in the water clear of the objects.
std::string BodyPlacementProblem(const Scenario& scenario, const Pose2& nose,
                                 const std::array<double, 2>& q_rad);

/// The fully resolved scenario as YAML text (every default visible).
std::string ScenarioToYaml(const Scenario& scenario);

/// A 64-bit FNV-1a digest (16 hex digits) of the resolved scenario (ScenarioToYaml) without its
/// network section (endpoints and clock may differ between the services of one run): the
/// services check that they run one scenario, a sweep that a kept run is the plan's.
std::string ScenarioDigest(const Scenario& scenario);

}  // namespace efish::scenario
