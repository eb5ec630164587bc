// The sensorimotor controller (docs/control.md): an open-loop schedule of gait changes, the
// period means of the currents and of the body's curvature, the curvature correction, the
// reference of the front term (start, free space, or lagged by one period: a looming signal),
// the avoidance law, and turns that keep their direction for a while once started. It sees
// currents and the body's curvature, never the electric model.
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

#include "efish/control/cpg.h"
#include "efish/control/sensing.h"

namespace efish::control {

/// From t_s on, the gait parameters it gives (absent = unchanged). Angles in radians.
struct GaitChange {
  double t_s = 0.0;
  std::optional<double> amplitude_rad, frequency_hz, wave_number, curvature_rad;
};

/// Reference of the front current in c_h.
enum class Baseline {
  kStart,      ///< the corrected means of the first full period
  kFreeSpace,  ///< the free-space table at alpha = 0
  kLagged,     ///< the corrected means one undulation period earlier (a looming signal)
};
inline const schema::EnumTable<Baseline> kBaselines = {{"start", Baseline::kStart},
                                                       {"free_space", Baseline::kFreeSpace},
                                                       {"lagged", Baseline::kLagged}};

struct SensorimotorOptions {
  bool closed_loop = false;          ///< false: the schedule alone sets the gait
  std::vector<GaitChange> schedule;  ///< increasing times
  bool correction = true;            ///< curvature correction with the free-space table
  Baseline baseline = Baseline::kStart;
  /// 0: the law at every tick. > 0: a turn, once started, keeps its sign and its last curvature
  /// for this many undulation periods after the signals fall back inside the dead zone.
  double hold_turn_periods = 0.0;
  AvoidanceOptions avoidance;  ///< approach_only follows baseline == kLagged
  std::size_t capacity = 416;  ///< samples kept by the period means
};

/// One electric sample as the controller sees it.
struct SensedCurrents {
  double t_s = 0.0;             ///< time of the body the currents belong to
  double alpha_body_rad = 0.0;  ///< that body's curvature (minus the mean joint angle)
  Currents I{};                 ///< [A]
};

/// The command and its diagnostics.
struct SensorimotorReport {
  GaitCommand command;
  Currents I{}, Ibar{}, Ic{};  ///< last raw, period-mean and corrected currents [A]
  double c_f = 0.0, c_h = 0.0;
};

class Sensorimotor {
 public:
  Sensorimotor(SensorimotorOptions options, FreeSpaceTable table, GaitCommand initial);

  /// Forgets the means, the references and the schedule's progress; back to the initial gait.
  void Reset();
  /// One tick at time t: the schedule up to t, then (if given) the new sample.
  const SensorimotorReport& Update(double t_s, const SensedCurrents* sensed);

  const FreeSpaceTable& table() const { return table_; }

 private:
  SensorimotorOptions options_;
  FreeSpaceTable table_;
  GaitCommand initial_;
  // Run state.
  PeriodMean means_, curvature_;
  bool have_baseline_ = false;
  Currents baseline_{}, free0_{};
  std::deque<std::pair<double, Currents>> history_;  // corrected means (lagged)
  int turn_sign_ = 0;                                // latched turn
  double held_alpha_ = 0.0, last_active_t_ = 0.0;
  std::size_t next_change_ = 0;
  GaitCommand command_, in_effect_;  // being built / last sent to the CPG
  SensorimotorReport report_;
};

}  // namespace efish::control
