// Verification of the hydrodynamic model (docs/physics.md section 4) and the free-swimming study of
// the AmphiBot with prescribed joint angles q_i(t) = alpha + A sin(2 pi nu t - 2 pi k i / N).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "efish/validation/verdict.h"

namespace efish::validation {

struct LighthillPoint {
  double amplitude_m;  ///< tail amplitude H of the tethered test body
  double thrust_N;     ///< model: cycle-averaged tether force
  double lighthill_N;  ///< 1/4 m w^2 H^2
  double relative_error;
};

/// A travelling wave towed at a constant speed U > 0 (the same 20-link body), against
/// Lighthill's elongated-body formulas evaluated on the same tail motion: mean thrust
/// m <w h_t - w^2 / 2> and mean power m U <w h_t> (w: the tail's velocity normal to it, h_t: its
/// lateral velocity, m: the added mass per length at the tail).
struct TowedPoint {
  double slip;         ///< U / c
  double amplitude_m;  ///< tail amplitude
  double thrust_N;     ///< model: cycle-averaged forward force of the fluid
  double lighthill_thrust_N;
  double power_W;  ///< model: cycle-averaged joint power
  double lighthill_power_W;
  double efficiency;                 ///< model: thrust U / power
  double lighthill_efficiency;       ///< of Lighthill's thrust and power on the same motion
  double wave_efficiency;            ///< the travelling-wave closed form (1 + U / c) / 2
  double thrust_error, power_error;  ///< relative to Lighthill's
};

/// A travelling wave h = H (x/L)^2 sin(k x - w t) towed at U on an N-link body, against the
/// closed forms of Lighthill's theory computed from h alone: thrust m/4 [H^2 (w^2 - U^2 k^2) -
/// U^2 H'^2] and power m U w (w - U k) H^2 / 2 (H, H' at the tail).
struct ClosedFormPoint {
  int links;
  double amplitude_m;  ///< H
  double slip;         ///< U / c
  double thrust_N, closed_thrust_N;
  double power_W, closed_power_W;
  double thrust_error, power_error;  ///< relative to the closed forms
};

/// The power balance of 10 s of PD-driven swimming with the whole fluid model.
struct PowerBalance {
  double dt_s;
  double joint_work_J;             ///< int tau . qd dt
  double fluid_work_J;             ///< int of the explicit fluid wrenches' power (tail, drag)
  double kinetic_energy_change_J;  ///< body + added mass
  double residual;                 ///< |joint + fluid - dKE| / int |tau . qd| dt
};

struct SwimPoint {
  double frequency_hz, amplitude_deg, wave_number;
  double speed_m_s;          ///< cycle-averaged forward speed in the periodic regime
  double speed_bl_s;         ///< body lengths per second
  double wave_speed_m_s;     ///< c = nu L / k
  double slip;               ///< U / c
  double strouhal;           ///< f (2 H_tail) / U
  double periodic_change;    ///< |U(last period) - U(previous)| / U
  double heading_drift_deg;  ///< change of the cycle-averaged heading per period (last 5)
};

struct HydroReport {
  double energy_drift = 0;     ///< reactive only, no tail term, no torques: body + added KE, 10 s
  double dalembert_force = 0;  ///< |net force| / (m_n L U^2), steady translation at incidence
  double munk_error = 0;       ///< |moment - Munk| / |Munk|
  /// Prescribed acceleration from rest of the rigid straight body: the chain's force / moment
  /// against the textbook mass + added mass, relative to the added part.
  double added_lateral_error = 0, added_axial_error = 0, added_yaw_error = 0;
  /// Towed rigid at 0.2 m/s, forward and sideways, every fluid term on: the tow force against
  /// the drag integrated by hand over the body's sections, relative errors (TowedRigid).
  double towed_axial_error = 0, towed_lateral_error = 0, towed_moment_error = 0,
         towed_tail_error = 0;
  std::vector<LighthillPoint> lighthill;
  std::vector<TowedPoint> towed;
  /// Per U / c (0.3, 0.6): N = 20 ... 320 links with H / L = 0.04 ... 0.0025 (both halved).
  std::vector<ClosedFormPoint> closed_form;
  std::vector<PowerBalance> power_balance;  ///< at dt = 1, 0.5 and 0.25 ms  ///< U / c = 0.3, 0.6,
                                            ///< 0.9, each at falling amplitudes
  double mirror_error =
      0;                 ///< (alpha, A) vs (-alpha, -A): max |y + y'|, |theta + theta'| over 10 s
  SwimPoint paper_gait;  ///< the paper's gait (control::kPaper*: nu, A, k)
  std::vector<SwimPoint> speed_vs_frequency, speed_vs_amplitude;
};

struct HydroOptions {
  bool sweeps = true;  ///< the speed curves (slower)
};

HydroReport CheckHydro(const HydroOptions& options = {});

/// The straight AmphiBot held rigid and accelerated from rest (sideways, forward, in yaw about
/// the nose) through the chain with the fluid's added mass folded in, against the textbook mass
/// + added mass C_A rho pi b^2 per length (the sections' coefficients): errors relative to the
/// added part.
struct PrescribedAccelerationErrors {
  double lateral = 0, axial = 0, yaw = 0;
};
PrescribedAccelerationErrors PrescribedAcceleration(int slices_per_module = 8);

/// The straight AmphiBot held rigid and towed at `speed_m_s`, forward (along its axis) and
/// sideways, through the whole fluid model (default options): the tow force and, sideways, its
/// moment about the nose, against the resistive drag integrated by hand from the body's
/// dimensions (RobotGeometry: the modules' section 2 (w + h) around and h tall, the fin's, the
/// blunt nose's w h) and, sideways, Lighthill's tail term 1/2 m_n U^2 along the body. Relative
/// errors.
struct TowedRigidErrors {
  double axial = 0, lateral = 0, moment = 0, tail = 0;
};
TowedRigidErrors TowedRigid(double speed_m_s = 0.2);

/// Free swimming from rest with prescribed joints for `duration` seconds (RK4, dt = 1 ms).
SwimPoint Swim(double frequency_hz, double amplitude_deg, double wave_number, double duration_s);

/// Each check against its bound (the ones the tests assert): the conservation and symmetry
/// checks, Lighthill's thrust (errors falling with the amplitude, the smallest under 5 %), the
/// paper's gait (forward at 0.05-0.25 m/s, slower than the wave, periodic, straight).
std::vector<Verdict> Verdicts(const HydroReport& r);

/// The report's numbers with its verdicts and "pass".
nlohmann::json ToJson(const HydroReport& r);
std::string ToMarkdown(const HydroReport& r);

}  // namespace efish::validation
