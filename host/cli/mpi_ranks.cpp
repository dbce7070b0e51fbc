#include "cli/mpi_ranks.hpp"

#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <thread>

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
  // The size by a non-blocking broadcast, tested every millisecond (a waiting rank sleeps where
  // a blocking one would spin a core), then the bytes.
  std::string broadcast(const std::string& from_root) override {
    auto n = static_cast<std::uint64_t>(rank_ == 0 ? from_root.size() : 0);
    MPI_Request request;
    mpi_check(MPI_Ibcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD, &request), "MPI_Ibcast");
    for (int done = 0, polls = 0;; ++polls) {
      mpi_check(MPI_Test(&request, &done, MPI_STATUS_IGNORE), "MPI_Test");
      if (done) break;
      if (polls > 100) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (n > INT_MAX) throw Error(ErrorKind::kUsage, "a command to the ranks passes 2 GiB");
    std::string bytes = rank_ == 0 ? from_root : std::string(n, '\0');
    mpi_check(MPI_Bcast(bytes.data(), static_cast<int>(n), MPI_BYTE, 0, MPI_COMM_WORLD),
              "MPI_Bcast");
    return bytes;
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
  // The MPI calls stay in the thread that initialised MPI (the main thread); other threads
  // (OpenMP, a service's HTTP threads) never make one.
  int provided = MPI_THREAD_SINGLE;
  mpi_check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  if (provided < MPI_THREAD_FUNNELED && rank_ == 0) {
    std::fprintf(stderr, "mpuface: warning: this MPI offers no MPI_THREAD_FUNNELED\n");
  }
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

void agree(ShardExchange& x, const std::string& failure) {
  for (const std::string& e : x.all_gather(failure)) {
    if (e.empty()) continue;
    const std::size_t bar = e.find('|');
    const std::string kind = e.substr(0, bar), message = e.substr(bar + 1);
    throw Error(kind == kind_name(ErrorKind::kParse)   ? ErrorKind::kParse
                : kind == kind_name(ErrorKind::kIo)    ? ErrorKind::kIo
                : kind == kind_name(ErrorKind::kUsage) ? ErrorKind::kUsage
                                                       : ErrorKind::kInternal,
                message);
  }
}

std::string failure_of(const std::string& prefix, const std::function<void()>& body) {
  try {
    body();
    return {};
  } catch (const Error& e) {
    return std::string(kind_name(e.kind())) + "|" + prefix + e.what();
  } catch (const std::exception& e) {
    return std::string(kind_name(ErrorKind::kInternal)) + "|" + prefix + e.what();
  }
}

int run_on_ranks(MpiRanks& ranks, const std::function<int()>& body) {
  if (ranks.size() == 1) return body();
  try {
    return body();
  } catch (const Error& e) {
    std::fprintf(stderr, "mpuface: rank %d of %d: %s: %s\n", ranks.rank(), ranks.size(),
                 kind_name(e.kind()), e.what());
    ranks.abort(exit_code(e.kind()));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mpuface: rank %d of %d: %s\n", ranks.rank(), ranks.size(), e.what());
    ranks.abort(exit_code(ErrorKind::kInternal));
  }
}

void MpiRanks::abort(int status) const {
#if MPUFACE_HAVE_MPI
  if (mpi_) MPI_Abort(MPI_COMM_WORLD, status);
#endif
  std::exit(status);
}

}  // namespace mpuface::cli
