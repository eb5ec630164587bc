// Sweeps under MPI (`mpirun -n N efish sweep ...`, docs/sweep.md): rank 0 reads DIR and hands
// every rank its share of the pending runs (round robin); each rank runs its share on one thread
// and sends each row to rank 0, which keeps it (DIR/runs/) as it arrives and writes the sweep's
// files. The rows do not depend on N or on the order runs finish.
#pragma once

#include <filesystem>

#include "efish/studies/sweep.h"

namespace efish::cli {

/// True when this process was started by an MPI launcher (mpirun, mpiexec, srun with PMI).
bool LaunchedByMpi();

/// MPI_Init on construction, MPI_Finalize on destruction.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Ends every rank with `status` (an error after the ranks started working together).
  [[noreturn]] void Abort(int status) const;

 private:
  int rank_ = 0, size_ = 1;
};

/// Rank 0's executor: gives each rank its share and gathers the rows.
studies::SweepExecutor MpiExecutor(const MpiSession& mpi);
/// The other ranks: run their share of the plan and send the rows to rank 0.
void RunMpiWorker(const MpiSession& mpi, const studies::SweepPlan& plan);

}  // namespace efish::cli
