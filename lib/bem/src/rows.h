// Rows of a block shared among the assembly team (efish/core/threads.h) by oneTBB. The calling
// thread works through the rows too, and at the end waits only for rows another thread has
// taken, never for a thread that has not been scheduled yet: on a loaded machine a step does
// not stall behind a descheduled helper, as an OpenMP team's closing barrier does, and an idle
// helper sleeps instead of spinning between steps. Each row must write only its own entries.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include "efish/core/threads.h"

namespace efish::bem {

/// The calling thread's arena for a team of `team` threads, one for all of the thread's loops,
/// so that a helper stays in it from one loop to the next (docs/bem.md, "Threads").
tbb::task_arena& AssemblyArena(int team);

template <class Row>
void ForEachRow(int begin, int end, const Row& row) {
  const int team = AssemblyThreads();
  if (team <= 1 || end - begin < 2) {
    for (int i = begin; i < end; ++i) row(i);
    return;
  }
  AssemblyArena(team).execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(begin, end), [&](const tbb::blocked_range<int>& r) {
      for (int i = r.begin(); i != r.end(); ++i) row(i);
    });
  });
}

/// Runs `side` as a task a helper may take while the caller runs `main` (which may share its own
/// rows by ForEachRow, the helper joining them once `side` is done); returns when both have.
/// One thread: side, then main. The two must write disjoint data.
template <class Side, class Main>
void Concurrently(const Side& side, const Main& main) {
  const int team = AssemblyThreads();
  if (team <= 1) {
    side();
    main();
    return;
  }
  AssemblyArena(team).execute([&] {
    tbb::task_group g;
    g.run([&] { side(); });
    try {
      main();
    } catch (...) {
      g.wait();
      throw;
    }
    g.wait();
  });
}

}  // namespace efish::bem
