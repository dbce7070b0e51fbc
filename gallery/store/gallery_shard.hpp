// A gallery split by subject into shards, and shards merged back (gallery_shard.cpp). Every
// shard is a normal gallery file: a subject's templates stay together (the part is a stable hash
// of the label), template ids, cohort statistics and the calibration are those of the whole
// gallery, and new enrollments into a shard take ids from the shard's own block, so that ids
// stay unique across shards and a merge never renumbers.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "store/gallery_store.hpp"

namespace mpuface {

// The part of `parts` that holds `subject`: fnv1a64 of the label, modulo parts.
std::size_t shard_of(const std::string& subject, std::size_t parts);
// OUT_DIR/STEM.PART-of-PARTS.db
std::filesystem::path shard_path(const std::filesystem::path& out_dir, const std::string& stem,
                                 std::size_t part, std::size_t parts);

struct ShardSummary {
  std::filesystem::path path;
  std::size_t part = 0;
  std::size_t subjects = 0, templates = 0;
};

// Writes the `parts` shards of `gallery` into out_dir (created if missing; existing shard files
// are refused). Error(kUsage) for a gallery that is itself a shard.
std::vector<ShardSummary> shard_gallery(const std::filesystem::path& gallery, std::size_t parts,
                                        const std::filesystem::path& out_dir);
// Error(kUsage), `what` first, unless `files` are every part of one split exactly once.
void check_shard_set(const std::vector<std::filesystem::path>& files, const std::string& what);
// One gallery from every shard of one split (checked: all parts, once each, none failing its
// checksums; no subject or template id twice), written to `out` (which must not exist).
ShardSummary merge_shards(const std::vector<std::filesystem::path>& shards,
                          const std::filesystem::path& out);

}  // namespace mpuface
