// The time-step path of the dynamics must not allocate: count heap allocations around it.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "efish/control/cpg.h"
#include "efish/control/pd.h"
#include "efish/dynamics/integrator.h"
#include "efish/hydro/fluid.h"
#include "efish/model/amphibot.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// Eigen takes its storage from malloc, not operator new: count malloc itself.
#if defined(__SANITIZE_ADDRESS__)
// Under AddressSanitizer (dev preset) malloc is ASan's: count through its allocation hook (the
// sanitizer runtime's interface; GCC ships no header for it).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void CountAllocation(const volatile void*, std::size_t) {
  ++g_allocations;
}
void IgnoreFree(const volatile void*) {}
const int g_hooks = __sanitizer_install_malloc_and_free_hooks(CountAllocation, IgnoreFree);
}  // namespace
#else
// This definition interposes on glibc's (operator new comes here too).
extern "C" void* __libc_malloc(std::size_t n);
extern "C" void* malloc(std::size_t n) {
  ++g_allocations;
  return __libc_malloc(n);
}
#endif

namespace efish {
namespace {

TEST(Allocation, TheCounterSeesAllocations) {
  const long before = g_allocations.load();
  auto* v = new std::vector<double>(10);
  EXPECT_GE(g_allocations.load() - before, 2);  // the vector object and its storage
  delete v;
  const long eigen_before = g_allocations.load();
  Eigen::VectorXd x(100);
  x.setZero();
  EXPECT_GE(g_allocations.load() - eigen_before, 1);  // and Eigen's
}

TEST(Allocation, IntegratorStepWithFluidForcesDoesNotAllocate) {
  const model::RobotGeometry g;
  dynamics::Model model = model::AmphiBotChain(g, 1000.0);
  const hydro::Fluid fluid(model::AmphiBotHydro(g), {});
  fluid.FoldAddedMass(model);
  const dynamics::ForceModel forces = [&](double t, const dynamics::State&,
                                          const dynamics::Data& data, Eigen::VectorXd& tau,
                                          dynamics::Wrenches& ext) {
    tau(0) = 0.05 * std::sin(5 * t);
    tau(1) = 0.05 * std::cos(5 * t);
    fluid.AddWrenches(data, ext);
  };
  for (dynamics::Scheme scheme : {dynamics::Scheme::kRK4, dynamics::Scheme::kSymplecticEuler}) {
    dynamics::Integrator integ(model, forces, scheme);
    dynamics::State s = dynamics::State::Zero(model);
    s.v0(3) = 0.1;
    integ.Step(0.0, 1e-3, s);  // warm up
    const long before = g_allocations.load();
    for (int n = 1; n <= 100; ++n) integ.Step(n * 1e-3, 1e-3, s);
    EXPECT_EQ(g_allocations.load() - before, 0);
    EXPECT_TRUE(s.position.allFinite());
  }
}

TEST(Allocation, CpgAndPdStepDoNotAllocate) {
  control::Cpg cpg;
  Eigen::VectorXd qd(2), qdot(2), q = Eigen::VectorXd::Zero(2), v = Eigen::VectorXd::Zero(2),
                                  tau(2);
  control::StageSetPoints stages;
  cpg.Step(1e-3);
  cpg.Step(1e-3, stages);  // sizes the stages
  cpg.SetPoints(qd, qdot);
  const long before = g_allocations.load();
  for (int n = 0; n < 100; ++n) {
    cpg.SetPoints(qd, qdot);
    control::PdTorques(control::PdGains{}, qd, qdot, q, v, tau);
    cpg.Step(1e-3);
  }
  for (int n = 0; n < 100; ++n) cpg.Step(1e-3, stages);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace efish
