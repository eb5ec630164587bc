#include "efish/dynamics/chain.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "efish/core/error.h"

namespace efish::dynamics {

void Model::Validate() const {
  if (bodies.empty()) throw InputError("chain: no body");
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    const std::string name = "chain body " + std::to_string(i) + " (" + b.name + ")";
    if (i == 0 ? b.parent != -1 : (b.parent < 0 || b.parent >= static_cast<int>(i))) {
      throw InputError(name + ": body 0 is the floating base; others need a lower-index parent");
    }
    if (i > 0 && std::abs(b.axis.norm() - 1.0) > 1e-12) throw InputError(name + ": axis not unit");
    const Mat6 I = b.TotalInertia();
    if (!I.allFinite() || (I - I.transpose()).norm() > 1e-12 * (1 + I.norm())) {
      throw InputError(name + ": inertia not finite and symmetric");
    }
    if (i == 0 || b.inertia.norm() > 0) {
      Eigen::SelfAdjointEigenSolver<Mat6> es(I);
      if (es.eigenvalues().minCoeff() <= 0 && i == 0) {
        throw InputError(name + ": the floating base needs a positive definite inertia");
      }
    }
  }
}

State State::Zero(const Model& model) {
  State s;
  s.q = Eigen::VectorXd::Zero(model.joints());
  s.qd = Eigen::VectorXd::Zero(model.joints());
  return s;
}

Data::Data(const Model& model) {
  const std::size_t n = model.bodies.size();
  X.resize(n);
  X0.resize(n);
  v.assign(n, Vec6::Zero());
  a.assign(n, Vec6::Zero());
  c.assign(n, Vec6::Zero());
  pA.assign(n, Vec6::Zero());
  U.assign(n, Vec6::Zero());
  IA.assign(n, Mat6::Zero());
  D.assign(n, 0.0);
  u.assign(n, 0.0);
  qdd = Eigen::VectorXd::Zero(model.joints());
}

}  // namespace efish::dynamics
