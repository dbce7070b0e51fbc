// The ranks of a sharded search: the processes of an `mpirun` job (Open MPI), or this process
// alone. Under mpirun (OMPI_COMM_WORLD_SIZE or PMI_SIZE in the environment) MPI is initialised
// and exchange() all-gathers over MPI_COMM_WORLD; otherwise there is one rank and all_gather
// returns this rank's bytes. A build without MPI refuses a job of more than one rank.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "identify/identify_sharded.hpp"

namespace mpuface::cli {

class MpiRanks {
 public:
  MpiRanks();   // MPI_Init under mpirun
  ~MpiRanks();  // MPI_Finalize
  MpiRanks(const MpiRanks&) = delete;
  MpiRanks& operator=(const MpiRanks&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  ShardExchange& exchange() { return *exchange_; }
  // Ends every rank of the job with `status` (MPI_Abort); a lone process just exits.
  [[noreturn]] void abort(int status) const;

 private:
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;
  std::unique_ptr<ShardExchange> exchange_;
};

// Every rank's failure ("KIND|message", empty: none) at every rank; the first one is thrown
// everywhere (as an Error of its kind), so that a shard that fails to open stops the whole job
// with one message, before any result.
void agree(ShardExchange& x, const std::string& failure);
// body()'s Error (or other exception) as agree() takes it, its message after `prefix`; empty
// when it returns.
std::string failure_of(const std::string& prefix, const std::function<void()>& body);
// body() on this rank. Alone, its errors leave as they are; under mpirun an error on one rank
// would leave the others waiting, so it is printed with the rank and ends the whole job
// (MPI_Abort, the exit status of its kind).
int run_on_ranks(MpiRanks& ranks, const std::function<int()>& body);

}  // namespace mpuface::cli
