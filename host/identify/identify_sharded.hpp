// Identification over a gallery split into shards, one a rank (an MPI process, or a test's
// simulated ranks): every rank matches the probes against its own shard and the ranks exchange
// only what the ranking needs, so that the result equals identify_batch_frames over the whole
// gallery (the same candidates, ranks and scores):
//   1. with the cascade (IdentifySettings::rerank), each rank screens its shard and sends its
//      best `rerank` (screening key, template id) pairs a probe; every rank picks the same global
//      best `rerank` from the union (the whole gallery's best are among each shard's best), ties
//      to the lower template id as the whole gallery's item order has them;
//   2. each rank matches its share of those fully (without the cascade: its whole shard);
//   3. each rank sends its best `top_k` subjects' best candidates a probe (every subject's with
//      top_k = 0); every rank ranks the union.
// Template ids must be unique across shards (gallery shard keeps them).
#pragma once

#include <string>
#include <vector>

#include "identify/identify.hpp"

namespace mpuface {

// What the ranks of one identification share. all_gather: every rank's bytes, in rank order, at
// every rank (each rank calls it the same number of times, in the same order).
class ShardExchange {
 public:
  virtual ~ShardExchange() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  virtual std::vector<std::string> all_gather(const std::string& mine) = 0;
  // Rank 0's bytes at every rank (the other ranks' `from_root` is not read). A rank may wait in
  // it for long (a service's ranks between requests), so an implementation should wait without
  // spinning; this default is an all_gather.
  virtual std::string broadcast(const std::string& from_root) {
    return all_gather(rank() == 0 ? from_root : std::string()).front();
  }
};

// One rank: `shard` is this rank's part of the gallery (possibly empty), `matcher` prepared with
// shard.items(). Every rank gets the whole ranked result. Template ids seen twice across the
// shards give Error(kUsage).
std::vector<std::vector<Candidate>> identify_batch_sharded(const Matcher& matcher,
                                                           const LoadedGallery& shard,
                                                           const std::vector<ProbeFrames>& probes,
                                                           const IdentifySettings& settings,
                                                           ShardExchange& exchange);

}  // namespace mpuface
