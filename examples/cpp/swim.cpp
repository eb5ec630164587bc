// Swimming without the rest of the simulator: the AmphiBot chain with its added mass, the
// Lighthill fluid forces, a CPG and PD joints, integrated open loop for 5 s.
#include <cmath>
#include <cstdio>

#include "efish/control/cpg.h"
#include "efish/control/pd.h"
#include "efish/dynamics/integrator.h"
#include "efish/hydro/fluid.h"
#include "efish/model/amphibot.h"

int main() {
  using namespace efish;
  const model::RobotGeometry robot;
  dynamics::Model model = model::AmphiBotChain(robot, 1000.0);
  hydro::Options fluid_options;  // water, the default coefficients
  hydro::Fluid fluid(model::AmphiBotHydro(robot), fluid_options);
  fluid.FoldAddedMass(model);
  control::Cpg cpg(control::CpgOptions{}, control::GaitCommand{});  // 25 deg, 0.8 Hz, k = 0.5
  const control::PdGains pd;
  Eigen::VectorXd q_d(2), qdot_d(2);
  const dynamics::ForceModel forces = [&](double, const dynamics::State& s,
                                          const dynamics::Data& data, Eigen::VectorXd& tau,
                                          dynamics::Wrenches& ext) {
    control::PdTorques(pd, q_d, qdot_d, s.q, s.qd, tau);
    fluid.AddWrenches(data, ext);
  };
  dynamics::Integrator integrator(model, forces, dynamics::Scheme::kRK4);
  dynamics::State s = dynamics::State::Zero(model);
  const double dt = 1e-3;
  for (int n = 0; n < 5000; ++n) {
    cpg.SetPoints(q_d, qdot_d);
    integrator.Step(n * dt, dt, s);
    cpg.Step(dt);
    if (n % 1000 == 999) {
      std::printf("t = %.0f s: nose at (%.4f, %.4f) m, q = (%.1f, %.1f) deg\n", (n + 1) * dt,
                  s.position.x(), s.position.y(), RadToDeg(s.q(0)), RadToDeg(s.q(1)));
    }
  }
  std::printf("mean forward speed %.4f m/s\n", s.position.x() / 5.0);
  return std::isfinite(s.position.x()) ? 0 : 1;
}
