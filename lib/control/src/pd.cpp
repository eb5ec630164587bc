#include "efish/control/pd.h"

#include <algorithm>

#include "efish/core/error.h"

namespace efish::control {

void PdGains::Validate() const {
  if (!(kp >= 0 && kd >= 0 && max_torque > 0)) {
    throw InputError("pd: kp, kd must be >= 0 and max_torque > 0");
  }
}

void PdTorques(const PdGains& g, const Eigen::VectorXd& q_d, const Eigen::VectorXd& qdot_d,
               const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, Eigen::VectorXd& tau) {
  tau.resize(q.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    tau(i) = std::clamp(g.kp * (q_d(i) - q(i)) + g.kd * (qdot_d(i) - qdot(i)), -g.max_torque,
                        g.max_torque);
  }
}

}  // namespace efish::control
