// The ranks of a sharded search: the processes of an `mpirun` job (Open MPI), or this process
// alone. Under mpirun (OMPI_COMM_WORLD_SIZE or PMI_SIZE in the environment) MPI is initialised
// and exchange() all-gathers over MPI_COMM_WORLD; otherwise there is one rank and all_gather
// returns this rank's bytes. A build without MPI refuses a job of more than one rank.
#pragma once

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

}  // namespace mpuface::cli
