#include "rows.h"

#include <memory>

namespace efish::bem {

tbb::task_arena& AssemblyArena(int team) {
  thread_local std::unique_ptr<tbb::task_arena> arena;
  if (!arena || arena->max_concurrency() != team) arena = std::make_unique<tbb::task_arena>(team);
  return *arena;
}

}  // namespace efish::bem
