// Threads and reproducible numbers (docs/bem.md, "Threads"). Eigen's matrix products split
// their sums into blocks whose size depends on the number of threads, so the same product on one
// and on two threads differs in the last bits, and a closed-loop run carries that difference
// along. Within a SerialProducts scope Eigen multiplies on the calling thread alone, while the
// assembly loops (the BEMs' AddElementPairs, the fast step's robot block), which give the same
// bits however their rows are shared, keep the caller's team: a solve made in such a scope gives
// the same numbers on any number of threads.
#pragma once

#include <functional>

namespace efish {

class SerialProducts {
 public:
  SerialProducts();
  ~SerialProducts();
  SerialProducts(const SerialProducts&) = delete;
  SerialProducts& operator=(const SerialProducts&) = delete;

 private:
  int saved_ = 0;  // the caller's team, restored at the end of the outermost scope
};

/// Threads for the assembly loops: the caller's team (as it was outside any SerialProducts);
/// one inside an OpenMP parallel region.
int AssemblyThreads();

/// Makes the calling thread a background one: the idle scheduling class (it takes a core only
/// when nothing else would run there, and gives it up as soon as something would; where the
/// class is refused, the lowest nice value), and a team of one for its products and loops, whose
/// blocks are the same as on any team: what it computes has the bits the caller's would.
void BecomeBackgroundThread();

/// What a solve calls (at most once) when it has done the work it shares among threads and goes
/// on alone (the 2-D fast step, before GMRES): the other cores are free from there on, for the
/// caller's own work (CoupledLoop's motion ahead). Empty: nobody is waiting for them.
using CoresFree = std::function<void()>;

}  // namespace efish
