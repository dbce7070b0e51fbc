#include "cli/serve_shards.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <thread>

#include <spdlog/spdlog.h>

#include "cli/mpi_ranks.hpp"
#include "cli/search_probes.hpp"
#include "cli/shard_commands.hpp"
#include "cli/sharded_backend.hpp"
#include "mpuface/error.hpp"
#include "store/gallery_store.hpp"

namespace mpuface::cli {

namespace {

// The file of the split that holds part `rank` (by its shard tag, not its name's order).
std::filesystem::path part_file(const std::string& dir, int rank, int ranks) {
  const std::vector<std::filesystem::path> files = shard_files(dir);
  if (files.size() != static_cast<std::size_t>(ranks)) {
    throw Error(ErrorKind::kUsage, "serve --shards " + dir + ": " + std::to_string(files.size()) +
                                       " shards for " + std::to_string(ranks) +
                                       " ranks; serve takes one shard a rank (mpirun -np " +
                                       std::to_string(files.size()) + ")");
  }
  for (const std::filesystem::path& f : files) {
    const std::optional<ShardTag> tag = GalleryStore::open(f, false).shard_tag();
    if (tag && tag->part == static_cast<std::size_t>(rank)) return f;
  }
  throw Error(ErrorKind::kUsage, dir + ": no shard holds part " + std::to_string(rank));
}

void throw_unless_ok(const Status& s) {
  if (!s.ok()) throw_status(s);
}

// Fault injection for the tests: MPUFACE_TEST_EXIT_RANK=r ends rank r (r > 0) at its first
// identify without a word, as a rank that crashes would; the job must end.
bool exits_here(int rank) {
  const char* r = std::getenv("MPUFACE_TEST_EXIT_RANK");
  return r && rank > 0 && std::atoi(r) == rank;
}

void worker_loop(Engine& engine, ShardExchange& x) {
  for (;;) {
    const std::string command = x.broadcast({});
    if (exits_here(x.rank()) && !command.empty() &&
        static_cast<ShardCommand>(command.front()) == ShardCommand::kIdentify) {
      std::_Exit(9);
    }
    if (run_command(engine, command, x).command == ShardCommand::kStop) return;
  }
}

}  // namespace

int serve_shards(const ServeShardsSettings& s) {
  MpiRanks ranks;
  ShardExchange& x = ranks.exchange();
  return run_on_ranks(ranks, [&] {
    std::unique_ptr<Engine> engine;
    std::filesystem::path mine;
    agree(x, failure_of("rank " + std::to_string(ranks.rank()) + ": ", [&] {
            mine = part_file(s.shards, ranks.rank(), ranks.size());
            EngineSettings es = s.engine;
            es.create = false;
            throw_unless_ok(Engine::open(mine.string(), es, engine));
            // Every template's checksum before anything is served (Engine::open decodes them;
            // check() also reads the blobs' checksums).
            throw_unless_ok(engine->check());
          }));
    std::vector<ShardReply> started;
    for (const std::string& bytes : x.all_gather(encode_reply(counts_reply(*engine)))) {
      started.push_back(decode_reply(bytes));
    }
    spdlog::info("rank {} of {}: shard {} ({} templates)", ranks.rank(), ranks.size(),
                 mine.string(), started[static_cast<std::size_t>(ranks.rank())].templates);
    if (ranks.rank() != 0) {
      worker_loop(*engine, x);
      return 0;
    }
    ShardedBackend backend(*engine, x, s.shards, s.engine.max_batch, started);
    service::Service service(backend, s.service);
    const int bound = service.start(s.host, s.port);
    const EngineStats stats = backend.stats();
    const std::string url_host =
        s.host.find(':') == std::string::npos ? s.host : "[" + s.host + "]";
    std::printf(
        "mpuface serve: listening on %s://%s:%d (shards %s: %d ranks, %zu subjects, %zu "
        "templates, matcher %s; rank 0 pid %d)\n",
        s.service.tls_cert.empty() ? "http" : "https", url_host.c_str(), bound, s.shards.c_str(),
        ranks.size(), stats.subjects, stats.templates, stats.matcher.c_str(),
        static_cast<int>(::getpid()));
    std::fflush(stdout);
    // The signal's thread stops the service (requests in flight finish: their commands still
    // run here), then the command loop; MPI's calls stay in this thread.
    std::thread stopper([&] {
      int signal_number = 0;
      sigwait(&s.stop_signals, &signal_number);
      spdlog::info("signal {}: stopping (requests in flight finish)", signal_number);
      service.stop();
      backend.stop();
    });
    try {
      backend.run();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mpuface: rank 0 of %d: the ranks fell out of step: %s\n", ranks.size(),
                   e.what());
      ranks.abort(exit_code(ErrorKind::kInternal));
    }
    stopper.join();
    return 0;
  });
}

}  // namespace mpuface::cli
