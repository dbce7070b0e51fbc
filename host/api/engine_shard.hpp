// An Engine as one shard of a gallery that several processes serve together (`mpuface serve
// --shards` under mpirun): each process opens an Engine on its shard file, and the process that
// speaks HTTP runs the parts of enroll, identify and verify apart: it prepares probes and builds
// templates itself, sends them on, and every shard matches, stores or removes what is its own.
// The ranking over all shards is identify_batch_sharded's (equal to one Engine over the whole
// gallery). Every function throws (Error, api::StatusError); the caller makes them a Status.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "api/engine_impl.hpp"
#include "identify/identify_sharded.hpp"

namespace mpuface {

struct EngineShard {
  // Engine::identify's preparation: the scan checked, then prepared in a preparation slot.
  static PreparedProbe prepare(Engine& e, const Scan& probe, const std::string& name);
  // Engine::enroll in two halves: the template built (in the calling thread) ...
  static EnrollResult build(Engine& e, const Scan& scan, const std::string& subject,
                            const std::string& name);
  // ... and stored into this shard with its cohort statistics, and matched from then on.
  static Enrollment commit(Engine& e, EnrollResult r, const std::string& subject,
                           const std::string& name);
  // Loads what another connection committed to the shard file since the last look.
  static void refresh(Engine& e);
  // This shard's part of one identification over all shards (every rank calls it with the same
  // probes, in the same order): every rank gets the whole ranking, top_k subjects a probe
  // (0 = all).
  static std::vector<std::vector<Candidate>> identify(Engine& e,
                                                      const std::vector<ProbeFrames>& probes,
                                                      std::size_t top_k, ShardExchange& exchange);
  // The first k of a ranking as Engine::identify reports them, with the open-set decision of
  // this engine's calibration (every shard carries the whole gallery's).
  static void decide(Engine& e, const std::vector<Candidate>& ranked, std::size_t k,
                     IdentifyResult& out);
  // Engine::verify's matching on this shard; nullopt when the subject is not here.
  static std::optional<Verification> verify(Engine& e, const ProbeFrames& frames,
                                            const std::string& subject, bool& calibrated);
  // The top_k that a caller's k needs: k itself, or more where the decision's normalisation
  // reads more candidates than k; 0 (every subject) stays 0.
  static std::size_t top_k_for(const Engine& e, std::size_t k);
};

}  // namespace mpuface
