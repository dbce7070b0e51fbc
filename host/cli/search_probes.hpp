// What `mpuface search` keeps of a probe (cmd_search.cpp): its frames as matching takes them and
// what its result line reports, prepared here or on another rank of a sharded search and sent
// over (put_probe / get_probe); and the shards a rank of a sharded search opens.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "identify/identify.hpp"
#include "identify/wire.hpp"
#include "mpuface/scan_io.hpp"

namespace mpuface::cli {

struct SearchProbe {
  std::string name;               // as given, or the manifest's path
  std::filesystem::path path;     // the file read
  std::string subject, category;  // from the manifest, else empty
  bool prepared = false;
  std::vector<Scan> frames;  // the canonical-frame crop first, then any other frames
  nlohmann::json quality;
  std::size_t probe_points = 0;
  double prepare_ms = 0;
  std::string error, error_kind;  // why it was not searched

  ProbeFrames frame_ptrs() const;
};

// Reads and prepares probe i of [first, last) where (i - first) % stride == offset, in parallel
// (a probe a thread); a probe that fails keeps its error.
void prepare_probes(std::vector<SearchProbe>& probes, std::size_t first, std::size_t last,
                    std::size_t offset, std::size_t stride, const ScanReadOptions& read);
// The prepared state of a probe (not its name: every rank has the list).
void put_probe(wire::Writer& w, const SearchProbe& p);
void get_probe(wire::Reader& r, SearchProbe& p);

// The .db files of `dir` in name order, checked to be every part of one split exactly once
// (Error(kUsage) naming the folder otherwise).
std::vector<std::filesystem::path> shard_files(const std::filesystem::path& dir);
// The shards of rank `rank` of `ranks` (files j with j % ranks == rank) as one gallery, with the
// registered scans when `with_scans`; their score normalisation must agree.
LoadedGallery load_shards(const std::vector<std::filesystem::path>& files, int rank, int ranks,
                          bool with_scans);
// The same for a matcher that streams templates (Matcher::prepare_streamed): the shards' index
// only (`templates` empty), and `matcher` prepared from the shard files one template a thread at
// a time (a damaged template throws here, as load_shards would).
LoadedGallery prepare_shards_streamed(const std::vector<std::filesystem::path>& files, int rank,
                                      int ranks, Matcher& matcher);

}  // namespace mpuface::cli
