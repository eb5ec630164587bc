// Per-call cost of the recursive algorithms for the 3-body AmphiBot chain and a 12-link chain.
#include <benchmark/benchmark.h>

#include <random>

#include "efish/dynamics/algorithms.h"
#include "efish/model/amphibot.h"
#include "efish/validation/dynamics_checks.h"

namespace {

using namespace efish;

dynamics::Model MakeModel(int which) {
  if (which == 0) return model::AmphiBotChain(model::RobotGeometry{}, 1000.0);
  std::mt19937 rng(7);
  return validation::RandomChain(12, rng);
}

void BM_ABA(benchmark::State& st) {
  const dynamics::Model m = MakeModel(static_cast<int>(st.range(0)));
  std::mt19937 rng(1);
  const dynamics::State s = validation::RandomState(m, rng);
  dynamics::Data d(m);
  const Eigen::VectorXd tau = Eigen::VectorXd::Constant(m.joints(), 0.1);
  const dynamics::Wrenches f(m.bodies.size(), dynamics::Vec6::Constant(0.01));
  for (auto _ : st) {
    dynamics::ForwardDynamics(m, s, tau, f, d);
    benchmark::DoNotOptimize(d.qdd.data());
  }
  st.SetLabel(st.range(0) == 0 ? "amphibot (2 joints)" : "random chain (12 joints)");
}
BENCHMARK(BM_ABA)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_RNEA(benchmark::State& st) {
  const dynamics::Model m = MakeModel(static_cast<int>(st.range(0)));
  std::mt19937 rng(1);
  const dynamics::State s = validation::RandomState(m, rng);
  dynamics::Data d(m);
  const Eigen::VectorXd qdd = Eigen::VectorXd::Constant(m.joints(), 0.1);
  Eigen::VectorXd tau(m.joints());
  dynamics::Vec6 a0;
  for (auto _ : st) {
    dynamics::InverseDynamics(m, s, qdd, {}, d, a0, tau);
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_RNEA)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_CRBA(benchmark::State& st) {
  const dynamics::Model m = MakeModel(static_cast<int>(st.range(0)));
  std::mt19937 rng(1);
  const dynamics::State s = validation::RandomState(m, rng);
  dynamics::Data d(m);
  for (auto _ : st) benchmark::DoNotOptimize(dynamics::MassMatrix(m, s, d).data());
}
BENCHMARK(BM_CRBA)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
