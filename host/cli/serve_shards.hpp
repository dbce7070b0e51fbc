// `mpirun -np R mpuface serve --shards DIR`: the service over a gallery split by `gallery shard`
// into R parts, one a rank. Rank 0 speaks HTTP (ShardedBackend); every rank opens the Engine of
// its own part and runs the commands it is sent (shard_commands.hpp). Without mpirun, one
// process serves a split of one part.
#pragma once

#include <signal.h>

#include <string>

#include "mpuface/engine.hpp"
#include "service/service.hpp"

namespace mpuface::cli {

struct ServeShardsSettings {
  std::string shards;  // the folder of the split
  std::string host;
  int port = 0;
  EngineSettings engine;  // every rank's Engine (create is off: shards are never created)
  service::ServiceSettings service;
  sigset_t stop_signals;  // blocked by the caller before any thread started; rank 0 waits on them
};

// Serves until SIGINT / SIGTERM reaches rank 0 (mpirun forwards them to every rank; the others
// leave them to rank 0, which stops the service, finishes what is in flight and stops them).
// A shard that cannot be opened or fails its checks ends every rank with its message before
// anything is served; a rank that fails later ends the job (MPI_Abort).
int serve_shards(const ServeShardsSettings& s);

// Engine::open's (and check's) Status as the CLI's error, so the exit status is that of its kind.
[[noreturn]] void throw_status(const Status& s);

}  // namespace mpuface::cli
