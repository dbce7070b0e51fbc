#include "cli/mpi_ranks.hpp"

#include <climits>
#include <cstdint>
#include <cstdlib>

#include "mpuface/error.hpp"

#if MPUFACE_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only
#include <mpi.h>
#endif

namespace mpuface::cli {

namespace {

bool under_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"}) {
    if (std::getenv(v)) return true;
  }
  return false;
}

class OneRank final : public ShardExchange {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::vector<std::string> all_gather(const std::string& mine) override { return {mine}; }
};

#if MPUFACE_HAVE_MPI
void mpi_check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, text, &len);
    throw Error(ErrorKind::kInternal, std::string(what) + ": " + std::string(text, len));
  }
}

class WorldRanks final : public ShardExchange {
 public:
  WorldRanks(int rank, int size) : rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  // Sizes first (MPI_Allgather), then the bytes (MPI_Allgatherv, int counts: a message of 2 GiB
  // or more is refused, never truncated).
  std::vector<std::string> all_gather(const std::string& mine) override {
    const auto n = static_cast<std::uint64_t>(mine.size());
    std::vector<std::uint64_t> sizes(static_cast<std::size_t>(size_));
    mpi_check(MPI_Allgather(&n, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD),
              "MPI_Allgather");
    std::vector<int> counts(sizes.size()), offsets(sizes.size());
    std::uint64_t total = 0;
    for (std::size_t r = 0; r < sizes.size(); ++r) {
      if (sizes[r] > INT_MAX || total + sizes[r] > INT_MAX) {
        throw Error(ErrorKind::kUsage,
                    "sharded search: the ranks' messages pass 2 GiB "
                    "(use smaller --batch)");
      }
      counts[r] = static_cast<int>(sizes[r]);
      offsets[r] = static_cast<int>(total);
      total += sizes[r];
    }
    std::string all(total, '\0');
    mpi_check(MPI_Allgatherv(mine.data(), static_cast<int>(n), MPI_BYTE, all.data(), counts.data(),
                             offsets.data(), MPI_BYTE, MPI_COMM_WORLD),
              "MPI_Allgatherv");
    std::vector<std::string> out;
    for (std::size_t r = 0; r < sizes.size(); ++r) {
      out.push_back(all.substr(static_cast<std::size_t>(offsets[r]), sizes[r]));
    }
    return out;
  }

 private:
  int rank_, size_;
};
#endif

}  // namespace

MpiRanks::MpiRanks() {
  if (!under_mpirun()) {
    exchange_ = std::make_unique<OneRank>();
    return;
  }
#if MPUFACE_HAVE_MPI
  mpi_check(MPI_Init(nullptr, nullptr), "MPI_Init");
  mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  exchange_ = std::make_unique<WorldRanks>(rank_, size_);
#else
  const char* n = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (n && std::atoi(n) > 1) {
    throw Error(ErrorKind::kUsage,
                "this mpuface was built without MPI (libopenmpi-dev): run it without mpirun");
  }
  exchange_ = std::make_unique<OneRank>();
#endif
}

MpiRanks::~MpiRanks() {
#if MPUFACE_HAVE_MPI
  if (mpi_) MPI_Finalize();
#endif
}

void MpiRanks::abort(int status) const {
#if MPUFACE_HAVE_MPI
  if (mpi_) MPI_Abort(MPI_COMM_WORLD, status);
#endif
  std::exit(status);
}

}  // namespace mpuface::cli
