// Rank 0 of `mpuface serve --shards` under mpirun: the service's Backend over every rank's shard.
// HTTP threads prepare probes and build templates here, in parallel, on this rank's Engine; the
// commands (shard_commands.hpp) then go to every rank from ONE thread, the one that runs run()
// (MPI's calls stay in the thread that initialised it), one command at a time. Identifies that
// wait together go as one command (a batch of up to max_batch probes), as Engine batches them.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <future>
#include <mutex>
#include <string>
#include <vector>

#include "cli/shard_commands.hpp"
#include "service/backend.hpp"

namespace mpuface::cli {

class ShardedBackend final : public service::Backend {
 public:
  // `local`: this rank's shard; `name`: the shards' folder (what stats() reports); `parts`: the
  // shards, one a rank; `started`: every rank's counts at the start.
  ShardedBackend(Engine& local, ShardExchange& exchange, std::string name, std::size_t max_batch,
                 const std::vector<ShardReply>& started);

  Status enroll(const Scan& scan, const std::string& subject, Enrollment& out,
                const std::string& source_name) override;
  Status remove(const std::string& subject, std::size_t* templates_removed) override;
  Status identify(const Scan& probe, std::size_t k, IdentifyResult& out,
                  const std::string& source_name) override;
  Status verify(const Scan& probe, const std::string& subject, VerifyResult& out,
                const std::string& source_name) override;
  EngineStats stats() const override;

  // Sends the queued commands to every rank until stop() has been called and the queue is empty,
  // then the stop command. A failure that leaves the ranks out of step throws.
  void run();
  void stop();

 private:
  struct Job {
    bool identify = false;
    std::string command;       // not an identify
    std::vector<Scan> frames;  // an identify's
    std::size_t k = 0;         // an identify's
    std::chrono::steady_clock::time_point queued;
    std::promise<CommandOutcome> done;  // an identify's: its ranking alone in rankings[0]
    double queue_ms = 0, match_ms = 0;  // an identify's, set before `done`
    std::size_t batch = 0;
  };
  CommandOutcome submit(Job& job);
  void run_batch(std::vector<Job*>& jobs);
  void count(const std::vector<ShardReply>& replies);

  Engine& local_;
  ShardExchange& exchange_;
  const std::string name_;
  const std::size_t max_batch_;
  mutable std::mutex mutex_;
  std::condition_variable queued_;
  std::deque<Job*> queue_;
  bool stopping_ = false;
  std::uint64_t subjects_ = 0, templates_ = 0;  // over all ranks, after the last command
  std::uint64_t enrolls_ = 0, removes_ = 0, identifies_ = 0, verifies_ = 0, failures_ = 0;
  std::uint64_t batches_ = 0, batched_probes_ = 0;
};

}  // namespace mpuface::cli
