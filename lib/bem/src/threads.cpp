#include "efish/bem/threads.h"

#include <omp.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>

#include <memory>

#include "rows.h"

namespace efish::bem {

namespace {
// The team of the outermost SerialProducts on this thread, 0 outside one.
thread_local int t_team = 0;
// The innermost WhenCoresFree's function on this thread.
thread_local std::function<void()>* t_cores_free = nullptr;
}  // namespace

// Eigen asks omp_get_max_threads() for its products' threads (when no Eigen::setNbThreads was
// made, and efish makes none), so setting this thread's team to one serialises them.
SerialProducts::SerialProducts() {
  if (t_team > 0) return;  // nested: the outer scope holds the caller's team
  saved_ = omp_get_max_threads();
  t_team = saved_;
  omp_set_num_threads(1);
}

SerialProducts::~SerialProducts() {
  if (saved_ == 0) return;
  omp_set_num_threads(saved_);
  t_team = 0;
}

int AssemblyThreads() {
  // Inside an OpenMP loop (a calibration's configurations, a study's runs) each of its threads
  // assembles alone, as a nested OpenMP region would have.
  if (omp_in_parallel()) return 1;
  return t_team > 0 ? t_team : omp_get_max_threads();
}

tbb::task_arena& AssemblyArena(int team) {
  thread_local std::unique_ptr<tbb::task_arena> arena;
  if (!arena || arena->max_concurrency() != team) arena = std::make_unique<tbb::task_arena>(team);
  return *arena;
}

void BecomeBackgroundThread() {
  bool idle = false;
#ifdef SCHED_IDLE
  sched_param param{};
  param.sched_priority = 0;
  idle = pthread_setschedparam(pthread_self(), SCHED_IDLE, &param) == 0;
#endif
  if (!idle) (void)setpriority(PRIO_PROCESS, 0, 19);  // Linux: 0 is the calling thread
  omp_set_num_threads(1);
}

WhenCoresFree::WhenCoresFree(std::function<void()> f) : f_(std::move(f)), outer_(t_cores_free) {
  t_cores_free = &f_;
}

WhenCoresFree::~WhenCoresFree() {
  t_cores_free = outer_;
}

void CoresFree() {
  if (!t_cores_free || !*t_cores_free) return;
  const std::function<void()> f = std::move(*t_cores_free);
  *t_cores_free = nullptr;
  f();
}

}  // namespace efish::bem
