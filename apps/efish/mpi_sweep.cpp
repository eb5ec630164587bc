#include "mpi_sweep.h"

#include <mpi.h>

#include <cstdlib>
#include <string>
#include <vector>

namespace efish::cli {

namespace {

constexpr int kRowTag = 1;

// The pending indices, from rank 0 to all.
std::vector<int> BroadcastPending(std::vector<int> pending) {
  int n = static_cast<int>(pending.size());
  MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
  pending.resize(n);
  if (n > 0) MPI_Bcast(pending.data(), n, MPI_INT, 0, MPI_COMM_WORLD);
  return pending;
}

// A row travels as the JSON text {"index": i, "row": {...}}.
void ReceiveRow(const MPI_Status& probed, const studies::SweepDoneFn& done) {
  int bytes = 0;
  MPI_Get_count(&probed, MPI_CHAR, &bytes);
  std::string text(static_cast<std::size_t>(bytes), '\0');
  MPI_Recv(text.data(), bytes, MPI_CHAR, probed.MPI_SOURCE, kRowTag, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  const auto message = nlohmann::ordered_json::parse(text);
  done(message.at("index").get<int>(), message.at("row"));
}

}  // namespace

bool LaunchedByMpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"}) {
    if (std::getenv(name)) return true;
  }
  return false;
}

MpiSession::MpiSession() {
  MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  MPI_Finalize();
}

void MpiSession::Abort(int status) const {
  MPI_Abort(MPI_COMM_WORLD, status);
  std::exit(status);  // MPI_Abort does not return; this is for the compiler
}

studies::SweepExecutor MpiExecutor(const MpiSession& mpi) {
  const int size = mpi.size();
  return [size](const std::vector<int>& all, const studies::SweepRunFn& run,
                const studies::SweepDoneFn& done) {
    const std::vector<int> pending = BroadcastPending(all);
    const int n = static_cast<int>(pending.size());
    int expected = 0;  // rows the other ranks will send
    for (int k = 0; k < n; ++k) expected += k % size != 0 ? 1 : 0;
    auto drain = [&](bool wait) {
      while (expected > 0) {
        MPI_Status status;
        int ready = 1;
        if (wait) {
          MPI_Probe(MPI_ANY_SOURCE, kRowTag, MPI_COMM_WORLD, &status);
        } else {
          MPI_Iprobe(MPI_ANY_SOURCE, kRowTag, MPI_COMM_WORLD, &ready, &status);
        }
        if (!ready) return;
        ReceiveRow(status, done);
        --expected;
      }
    };
    for (int k = 0; k < n; k += size) {  // rank 0's share, keeping the others' rows as they come
      done(pending[k], run(pending[k]));
      drain(false);
    }
    drain(true);
  };
}

void RunMpiWorker(const MpiSession& mpi, const studies::SweepPlan& plan) {
  const std::vector<int> pending = BroadcastPending({});
  for (std::size_t k = mpi.rank(); k < pending.size(); k += mpi.size()) {
    const int index = pending[k];
    const std::string text =
        nlohmann::ordered_json{{"index", index},
                               {"row", studies::RunSweepPoint(plan, plan.points[index])}}
            .dump();
    MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, 0, kRowTag, MPI_COMM_WORLD);
  }
}

}  // namespace efish::cli
