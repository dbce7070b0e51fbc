// The commands of a sharded service (`mpuface serve --shards` under mpirun) and what each rank
// does with one. Rank 0 speaks HTTP and sends every command to every rank (ShardExchange::
// broadcast); each rank runs its part on the Engine of its own shard, and every command ends
// with one all_gather of the ranks' replies (an identify also exchanges what its ranking
// needs, identify_batch_sharded). Probes are prepared and templates built on rank 0 only; a rank
// stores what is its own:
//   identify  the probes' frames: every rank screens and matches its shard, the ranking merges;
//   enroll    a built template: stored by the rank of its subject's shard (shard_of);
//   remove    a subject: removed by every rank that holds it;
//   verify    a probe's frames and a subject: matched by the rank(s) holding the subject;
//   stop      every rank leaves its command loop.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "enroll/enroll.hpp"
#include "identify/identify_sharded.hpp"
#include "mpuface/engine.hpp"

namespace mpuface::cli {

enum class ShardCommand : std::uint8_t { kStop = 0, kIdentify, kEnroll, kRemove, kVerify };

std::string stop_command();
// probes[i]: the frames of probe i (PreparedProbe::frames, copied); top_k as in
// identify_batch_sharded.
std::string identify_command(const std::vector<std::vector<Scan>>& probes, std::size_t top_k);
std::string enroll_command(std::size_t owner_rank, const EnrollResult& built,
                           const std::string& subject, const std::string& source_name);
std::string remove_command(const std::string& subject);
std::string verify_command(const std::vector<Scan>& frames, const std::string& subject);

// One rank's answer to a command.
struct ShardReply {
  StatusCode code = StatusCode::kOk;
  std::string message;
  std::uint64_t subjects = 0, templates = 0;  // this shard's, after the command
  Enrollment enrollment;                      // enroll, from the owner
  std::uint64_t removed = 0;                  // remove: templates removed here
  bool found = false;                         // verify: the subject is here; then:
  VerifyResult verification;                  // subject, scores, threshold, template, calibrated
};

struct CommandOutcome {
  ShardCommand command = ShardCommand::kStop;
  std::vector<ShardReply> replies;               // a rank each, in rank order
  std::vector<std::vector<Candidate>> rankings;  // identify: a probe each (every rank ok)
};

// This rank's part of `command` on its shard `engine`; every rank of `exchange` calls it with
// the same command. A failure of this rank's part is its reply's status; a failure in the middle
// of an identify's exchange (which would leave the ranks out of step) throws.
CommandOutcome run_command(Engine& engine, const std::string& command, ShardExchange& exchange);

// This rank's counts as a reply (what the ranks tell each other when they start).
ShardReply counts_reply(const Engine& engine);
std::string encode_reply(const ShardReply& r);
ShardReply decode_reply(const std::string& bytes);

}  // namespace mpuface::cli
