#include "efish/core/threads.h"

#include <omp.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>

namespace efish {

namespace {
// The team of the outermost SerialProducts on this thread, 0 outside one.
thread_local int t_team = 0;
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

}  // namespace efish
