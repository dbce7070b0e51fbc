#include "cli/search_probes.hpp"

#include <algorithm>

#include "cli/match_cli.hpp"
#include "mpuface/error.hpp"
#include "store/gallery_load.hpp"
#include "store/gallery_shard.hpp"
#include "store/gallery_store.hpp"

namespace mpuface::cli {

ProbeFrames SearchProbe::frame_ptrs() const {
  ProbeFrames out;
  for (const Scan& s : frames) out.push_back(&s);
  return out;
}

void prepare_probes(std::vector<SearchProbe>& probes, std::size_t first, std::size_t last,
                    std::size_t offset, std::size_t stride, const ScanReadOptions& read) {
  std::vector<std::size_t> mine;
  for (std::size_t i = first; i < last; ++i) {
    if ((i - first) % stride == offset) mine.push_back(i);
  }
  const auto n = static_cast<std::ptrdiff_t>(mine.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    SearchProbe& p = probes[mine[static_cast<std::size_t>(k)]];
    try {
      const CliProbe c = load_probe(p.path.string(), read);
      for (const Scan* s : c.prepared.frames()) p.frames.push_back(*s);
      p.quality = quality_json(c);
      p.probe_points = c.prepared.scan.points.size();
      p.prepare_ms = c.ms;
      p.prepared = true;
    } catch (const Error& e) {
      p.error = e.what();
      p.error_kind = kind_name(e.kind());
    }
  }
}

void put_probe(wire::Writer& w, const SearchProbe& p) {
  w.put<std::uint8_t>(p.prepared ? 1 : 0);
  w.put_string(p.error);
  w.put_string(p.error_kind);
  w.put_string(p.quality.dump());
  w.put<std::uint64_t>(p.probe_points);
  w.put<double>(p.prepare_ms);
  w.put<std::uint64_t>(p.frames.size());
  for (const Scan& s : p.frames) wire::put_scan(w, s);
}

void get_probe(wire::Reader& r, SearchProbe& p) {
  p.prepared = r.get<std::uint8_t>() != 0;
  p.error = r.get_string();
  p.error_kind = r.get_string();
  p.quality = nlohmann::json::parse(r.get_string());
  p.probe_points = r.get<std::uint64_t>();
  p.prepare_ms = r.get<double>();
  p.frames.clear();
  const auto frames = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < frames; ++k) p.frames.push_back(wire::get_scan(r));
}

std::vector<std::filesystem::path> shard_files(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) {
    throw Error(ErrorKind::kIo, dir.string() + ": no such folder of shards");
  }
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".db") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw Error(ErrorKind::kUsage, dir.string() + ": no shards (.db files) in it");
  check_shard_set(files, dir.string());
  return files;
}

namespace {

// load_shards with the templates (and scans) or the index only; file_of[i]: the file of item i.
LoadedGallery gather_shards(const std::vector<std::filesystem::path>& files, int rank, int ranks,
                            bool with_templates, bool with_scans,
                            std::vector<std::size_t>& file_of) {
  LoadedGallery out;
  bool first = true;
  for (std::size_t j = 0; j < files.size(); ++j) {
    if (static_cast<int>(j % static_cast<std::size_t>(ranks)) != rank) continue;
    const GalleryStore store = GalleryStore::open(files[j], false);
    LoadedGallery g = with_templates ? load_gallery(store, with_scans) : load_gallery_index(store);
    note_older_templates(store, g.older_templates);
    if (first) {
      out.name = g.name;
      out.norm_scale = g.norm_scale;
      out.norm_matcher = g.norm_matcher;
      first = false;
    } else {
      out.name += ", " + g.name;
      if (g.norm_matcher != out.norm_matcher || g.norm_scale.mean != out.norm_scale.mean ||
          g.norm_scale.sd != out.norm_scale.sd) {
        throw Error(ErrorKind::kUsage, files[j].string() +
                                           ": its score normalisation differs from the other "
                                           "shards' (not shards of one gallery?)");
      }
    }
    const bool norms = !g.norms.empty();
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (with_templates) out.templates.push_back(std::move(g.templates[i]));
      file_of.push_back(j);
      if (i < g.scans.size()) out.scans.push_back(std::move(g.scans[i]));
      out.subjects.push_back(g.subjects[i]);
      out.template_ids.push_back(g.template_ids[i]);
      out.sources.push_back(g.sources[i]);
      if (norms) out.norms.push_back(g.norms[i]);
    }
    out.older_templates += g.older_templates;
  }
  // Items with and without statistics cannot be mixed: then none normalise (as in one gallery
  // without a complete cohort).
  if (out.norms.size() != out.size()) out.norms.clear();
  return out;
}

}  // namespace

LoadedGallery load_shards(const std::vector<std::filesystem::path>& files, int rank, int ranks,
                          bool with_scans) {
  std::vector<std::size_t> file_of;
  return gather_shards(files, rank, ranks, true, with_scans, file_of);
}

LoadedGallery prepare_shards_streamed(const std::vector<std::filesystem::path>& files, int rank,
                                      int ranks, Matcher& matcher) {
  std::vector<std::size_t> file_of;
  LoadedGallery g = gather_shards(files, rank, ranks, false, false, file_of);
  std::vector<std::string> paths;
  for (const std::filesystem::path& f : files) paths.push_back(f.string());
  prepare_from_stores(matcher, paths, file_of, g.template_ids);
  return g;
}

}  // namespace mpuface::cli
