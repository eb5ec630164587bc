// The three parts of the coupled simulator (paper section III; docs/simulator.md), each built
// from the same scenario: the swimming part (dynamics + fluid + CPG + PD; it owns simulated
// time), the electric part (the BEM solve around the current body) and the sensorimotor part
// (schedule, period means, correction, avoidance law). `Simulator` runs them in one process;
// `efish serve` runs each in its own process over ZeroMQ (docs/protocol.md). Both use these
// classes, so the two give the same numbers.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "efish/control/cpg.h"
#include "efish/control/sensing.h"
#include "efish/control/sensorimotor.h"
#include "efish/core/io.h"
#include "efish/scenario/scenario.h"
#include "efish/sim/exploration.h"

namespace efish::sim {

/// The body as the electric and control parts see it at one sensor tick.
struct BodySample {
  double t_s = 0.0;
  Pose2 nose;                     ///< head frame (nose) pose in the tank
  std::array<double, 2> q_rad{};  ///< joint angles
  double alpha_body_rad = 0.0;    ///< -mean joint angle: the body's current curvature
};

/// One electric solve.
struct ElectricSample {
  double t_s = 0.0;             ///< time of the body it was solved for
  double alpha_body_rad = 0.0;  ///< that body's curvature
  control::Currents I{};        ///< electrode currents [A]
  int elements = 0;             ///< BEM elements (scene + robot)
  double solve_s = 0.0;         ///< wall time of the solve
};

/// What the sensorimotor part answers at a tick: the gait command and its diagnostics.
using ControlReport = control::SensorimotorReport;

struct SimulationResult {
  /// "time limit", "left the tank" (the nose), "head inside <object>", "contact with <body>"
  /// (with contact: stop), or a networked run's own reasons.
  std::string end_reason;
  long contact_ticks = 0;  ///< sensor ticks with the body touching a wall or an object
  /// The times of those ticks [s] (slide: in the skin at the tick or at a step since the last).
  std::vector<double> contact_times_s;
  long crossing_ticks = 0;  ///< 1 when the run ended with the outline across a wall or object
  /// contact: slide: the smallest distance of the outline to a wall or an object over the ticks
  /// (NaN: never within 5 cm, or contact: stop) [m].
  double min_clearance_m = std::numeric_limits<double>::quiet_NaN();
  double first_contact_s = std::numeric_limits<double>::quiet_NaN();
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double realtime_factor = 0.0;  ///< simulated seconds per wall second
  double mean_speed_m_s = 0.0;   ///< path length of the nose / time (sampled at the electric rate)
  int electric_solves = 0;
  int elements = 0;              ///< largest BEM mesh of the run
  double electric_time_s = 0.0;  ///< wall time spent in the electric solves
  double electric_wait_s = 0.0;  ///< pipelined: wall time the loop waited for the solver
  CsvTable series{{"t_s"}};      ///< the time series (units in the column names)
  /// Contacts, coverage of the tank, path length and `safe_explore` (ExplorationMeter).
  Exploration exploration;
};

/// The swimming part. Ticks happen every round(1 / (rate_hz dt)) dynamics steps from t = 0; the
/// run ends at `simulation.duration_s`, on leaving the tank, or on contact (if asked).
/// Why a scene without the robot cannot be run (what to use instead).
inline constexpr const char* kNoRobotToSwim =
    "a run simulates the robot swimming; a scene without the robot is solved by efish currents";

class SwimPart {
 public:
  explicit SwimPart(const scenario::Scenario& scenario);
  ~SwimPart();

  /// Back to the start pose and an empty time series.
  void Reset();

  struct Tick {
    /// The run ends here, with no row: the nose is outside the tank or inside an object, or the
    /// outline crosses a wall or an object (the electric model has no solution there; with
    /// contact: stop every touch is a crossing, with slide the contact forces keep the outline
    /// out of the shapes).
    bool run_ended = false;
    std::string contact;  ///< slide: the body is in a wall's or an object's skin (empty: none)
  };
  /// Geometry checks at the current tick (records the end reason).
  Tick BeginTick();
  BodySample Body() const;
  /// Applies the command to the CPG and records the tick's row.
  void EndTick(const Tick& tick, const ControlReport& report);
  /// Integrates to the next tick; false when the run ends before another tick.
  bool Advance();
  /// Takes the state Advance integrates (body, CPG with its command, set points, torques, step
  /// count, a touch since the last tick) from another SwimPart of the same scenario: a copy
  /// advanced elsewhere then carries on this run exactly as if this one had advanced (CoupledLoop's
  /// motion ahead).
  void CopyMotionFrom(const SwimPart& other);

  double time() const;
  int steps_per_tick() const;
  /// The gait command the CPG is following.
  const control::GaitCommand& command() const;
  /// The run so far: series, end reason, simulated time, mean speed (wall-clock fields and
  /// electric counters are the caller's).
  SimulationResult Result() const;
  /// The time series so far (one row per tick), without a copy.
  const CsvTable& series() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The electric part: the scene's BEM blocks are factored once; each solve adds the robot.
class ElectricPart {
 public:
  /// Throws InputError when the robot's start body crosses the scene.
  explicit ElectricPart(const scenario::Scenario& scenario);
  ~ElectricPart();
  /// `cores_free`: ElectricModel::Solve's.
  ElectricSample Solve(const BodySample& body, const CoresFree& cores_free = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The free-space table of `control.free_space_table`, when the run uses one (closed loop or
/// the correction) and the key names a file: loaded, its `built for:` line checked against the
/// scenario's (the robot, gait, electric model and its mesh) and its curvatures against
/// `control.max_curvature_deg`; InputError naming the key and the file otherwise. ControlPart
/// and `efish run --check` call it.
std::optional<control::FreeSpaceTable> LoadFreeSpaceTableOf(const scenario::Scenario& scenario);

/// What the run refuses when it builds its electric model, at once and named by `source`: the
/// scenario's model built (a Gmsh body's file read, the scene's bodies checked against one
/// another) and the robot checked and meshed at its start pose (its body against the bodies, its
/// electrodes against the mesh sizes). `efish run --check` calls it, as ElectricPart does.
void CheckElectricModelOf(const scenario::Scenario& scenario, const std::string& source);

/// The sensorimotor part: open-loop schedule, period means, curvature correction, avoidance law.
class ControlPart {
 public:
  /// `free_space_out`: where to save a free-space table built for the run (empty: not saved).
  explicit ControlPart(const scenario::Scenario& scenario, const std::string& free_space_out = "");
  ~ControlPart();

  /// Forget the means and the baseline; back to the scenario's gait.
  void Reset();
  /// One tick at time t: the schedule up to t, then (if given) the new solve's currents.
  ControlReport Update(double t_s, const ElectricSample* solved);

  const control::FreeSpaceTable& table() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace efish::sim
