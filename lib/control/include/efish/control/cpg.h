// Central Pattern Generator: amplitude-controlled phase oscillators, one per joint
// (Ijspeert/Crespi; docs/physics.md section 5):
//   dtheta_i/dt = 2 pi nu_f + sum_j w r_j sin(theta_j - theta_i - phi_ij)
//   r_i'' = a (a/4 (R - r_i) - r_i'),  x_i'' = b (b/4 (X - x_i) - x_i'),  q_d,i = x_i + r_i
//   cos(theta_i)
// Nearest neighbours, phi_{i,i+1} = -2 pi k / N, phi_{i+1,i} = +2 pi k / N (the tail lags: the wave
// travels head to tail). R = A, X = -alpha: alpha > 0 bends the body to the left and turns the
// robot left (counter-clockwise); a positive joint angle bends the tail to the robot's right.
// The frequency and the phase lags follow their commanded values through a first-order filter
// (rate c), so that an abrupt change of nu or k leaves q_d and dq_d/dt continuous.
#pragma once

#include <Eigen/Core>
#include <array>

#include "efish/core/rules.h"
#include "efish/core/types.h"

namespace efish::control {

/// The paper's gait (II.B.1): A = 25 deg, nu = 0.8 Hz, k = 0.5. Every default of the gait (the
/// scenario's, the CPG's, the checks') is written here once.
inline constexpr double kPaperAmplitudeDeg = 25.0;
inline constexpr double kPaperFrequencyHz = 0.8;
inline constexpr double kPaperWaveNumber = 0.5;

/// What the CPG is asked to produce (changeable at any instant).
struct GaitCommand {
  double amplitude_rad = kPaperAmplitudeDeg * kPi / 180.0;  ///< A
  double frequency_hz = kPaperFrequencyHz;                  ///< nu
  double wave_number = kPaperWaveNumber;                    ///< k: waves along the body
  double curvature_rad = 0.0;  ///< alpha: average curvature per joint, > 0 turns left
};

/// Joint set points q_d and their time derivatives at one instant.
struct SetPoint {
  Eigen::VectorXd q, q_dot;
};

/// The set points at the four stages of one RK4 step of the oscillators (t, the two estimates at
/// t + h/2, t + h): what a body integrated by RK4 over the same step must see at its own stages,
/// so that body and CPG form one RK4 step of the coupled system (held set points cut the
/// coupled swim to first order in the time step).
using StageSetPoints = std::array<SetPoint, 4>;

struct CpgOptions {
  int joints = 2;
  /// a = b = c: the amplitude and offset convergence rates (time constant 2/a) and the frequency
  /// / phase-lag filter rate [1/s].
  double rate = 20.0;
  double coupling = 6.0;  ///< w [1/s]
  void Validate() const;

  /// The scenario keys (in `control`, docs/scenario.md).
  template <class V>
  void Visit(V& v) {
    v("cpg_rate", rate, schema::Positive());
    v("cpg_coupling", coupling, schema::NonNegative());
  }
};

class Cpg {
 public:
  explicit Cpg(CpgOptions options = {}, GaitCommand initial = {});

  /// Starts at rest: r = 0, x = 0, phases spaced at the steady lag (filters at the command).
  void Reset(const GaitCommand& command);
  void SetCommand(const GaitCommand& command) { command_ = command; }
  const GaitCommand& command() const { return command_; }

  /// Advances the oscillators by dt (RK4).
  void Step(double dt);
  /// Advances by dt and fills `stages` with the set points at the step's four RK4 stages
  /// (stages[0] is SetPoints() before the step). Does not allocate once `stages` has its sizes.
  void Step(double dt, StageSetPoints& stages);

  /// Joint set points q_d and their time derivatives.
  void SetPoints(Eigen::VectorXd& qd, Eigen::VectorXd& qd_dot) const;

  int joints() const { return options_.joints; }
  const Eigen::VectorXd& phases() const { return theta_; }
  const Eigen::VectorXd& amplitudes() const { return r_; }
  const Eigen::VectorXd& offsets() const { return x_; }
  double time() const { return t_; }

 private:
  // State vector: theta (N), r (N), dr (N), x (N), dx (N), nu_f, lag_f.
  void Derivative(const Eigen::VectorXd& y, Eigen::VectorXd& d) const;
  void Pack(Eigen::VectorXd& y) const;
  void Unpack(const Eigen::VectorXd& y);
  // The set points of the packed state y whose derivative is dy.
  void SetPointsOf(const Eigen::VectorXd& y, const Eigen::VectorXd& dy, Eigen::VectorXd& q,
                   Eigen::VectorXd& q_dot) const;

  CpgOptions options_;
  GaitCommand command_;
  Eigen::VectorXd theta_, r_, dr_, x_, dx_;
  double nu_f_ = 0.0, lag_f_ = 0.0;  // filtered frequency and neighbour lag 2 pi k / N
  double t_ = 0.0;
  // RK4 work space (the time step does not allocate).
  mutable Eigen::VectorXd y_, d_;
  Eigen::VectorXd k1_, k2_, k3_, k4_, tmp_;
};

}  // namespace efish::control
