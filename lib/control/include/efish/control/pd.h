// Joint PD controller with torque saturation (docs/physics.md section 5):
//   Gamma_i = clamp(Kp (q_d - q) + Kd (dq_d/dt - dq/dt), -tau_max, tau_max).
// Defaults: about 60 rad/s closed-loop bandwidth on the AmphiBot's last joint with its added mass
// (effective inertia ~ 6e-3 kg m^2): tracking within ~1 deg of a 25 deg, 2 Hz set point.
#pragma once

#include <Eigen/Core>

#include "efish/core/rules.h"

namespace efish::control {

struct PdGains {
  double kp = 20.0;         ///< [N m / rad]
  double kd = 0.5;          ///< [N m s / rad]
  double max_torque = 1.5;  ///< saturation [N m]
  void Validate() const;

  /// The scenario keys (in `control`, docs/scenario.md).
  template <class V>
  void Visit(V& v) {
    v("kp", kp, schema::NonNegative());
    v("kd", kd, schema::NonNegative());
    v("max_torque_Nm", max_torque, schema::Positive());
  }
};

/// Fills tau from the set points and the measured joint state.
void PdTorques(const PdGains& gains, const Eigen::VectorXd& q_d, const Eigen::VectorXd& qdot_d,
               const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, Eigen::VectorXd& tau);

}  // namespace efish::control
