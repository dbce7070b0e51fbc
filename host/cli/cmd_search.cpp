// mpuface search (--gallery G.db | --shards DIR) (--probes SCAN... | --manifest M.csv)
// --out results.jsonl [-k K] [--batch B] [--json]: batch identification. The gallery is loaded
// and the matcher prepared once; the probes are prepared in parallel, a batch at a time, and
// each batch is matched in one identify_batch_frames (one OpenCL launch for "adaptive"). Every
// probe gets one JSON line in the output: what `identify --json` reports for it (candidates,
// decision, quality), or the error that stopped it. The lines go to OUT.partial, renamed to OUT
// once every probe is done.
// With --shards (the files of `gallery shard`), under `mpirun -np R`: rank r opens shards
// r, r + R, ...; each batch's probes are prepared once, spread over the ranks, and sent to all;
// every rank matches its shards and identify_batch_sharded merges the ranks' candidates into the
// whole gallery's result; rank 0 writes the lines. An error on any rank ends the whole job.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "cli/identify_decision.hpp"
#include "cli/match_cli.hpp"
#include "cli/mpi_ranks.hpp"
#include "cli/progress.hpp"
#include "cli/search_probes.hpp"
#include "match/matchers.hpp"
#include "mpuface/manifest.hpp"

namespace mpuface::cli {

namespace {

// Exit status of a search in which some probes could not be read or prepared: their lines hold
// the error; every other probe was searched.
constexpr int kExitSomeProbesFailed = 12;

struct SearchOptions {
  std::string gallery, shards, manifest, out;
  std::vector<std::string> probes;
  std::size_t top_k = 10;
  std::size_t batch = 64;
  MatchCliOptions match;
  ScoreNormSettings norm;
};

std::vector<SearchProbe> probe_list(const SearchOptions& o) {
  std::vector<SearchProbe> out;
  if (!o.manifest.empty()) {
    const Manifest m = read_manifest(o.manifest);
    const std::filesystem::path dir = std::filesystem::path(o.manifest).parent_path();
    for (const ManifestEntry& e : m.entries) {
      if (e.role == "gallery") continue;
      SearchProbe p;
      p.name = e.path;
      p.path = dir / e.path;
      p.subject = e.subject;
      p.category = e.category;
      out.push_back(std::move(p));
    }
    if (out.empty()) {
      throw Error(ErrorKind::kUsage, o.manifest + ": no probe rows (every row has role gallery)");
    }
  }
  for (const std::string& s : o.probes) {
    SearchProbe p;
    p.name = s;
    p.path = s;
    out.push_back(std::move(p));
  }
  return out;
}

nlohmann::json probe_line(const SearchProbe& p, const std::vector<Candidate>& ranked,
                          const IdentifyDecision& d, std::size_t top_k) {
  nlohmann::json line = {{"probe", p.name}};
  if (!p.subject.empty()) line["manifest"] = {{"subject", p.subject}, {"category", p.category}};
  if (!p.prepared) {
    line["candidates"] = nlohmann::json::array();
    line["error"] = {{"kind", p.error_kind}, {"message", p.error}};
    return line;
  }
  nlohmann::json candidates = nlohmann::json::array();
  for (std::size_t i = 0; i < ranked.size() && (top_k == 0 || i < top_k); ++i) {
    candidates.push_back(candidate_json(ranked[i]));
  }
  line["candidates"] = std::move(candidates);
  line["decision"] = decision_json(d, ranked);
  line["quality"] = p.quality;
  line["probe_points"] = p.probe_points;
  line["frames"] = p.frames.size();
  line["timings_ms"] = {{"prepare", p.prepare_ms}};
  return line;
}

// Batch [first, last): every rank prepares its share, and the shares go to every rank.
void prepare_batch(std::vector<SearchProbe>& probes, std::size_t first, std::size_t last,
                   const ScanReadOptions& read, ShardExchange& x) {
  const auto ranks = static_cast<std::size_t>(x.size()), me = static_cast<std::size_t>(x.rank());
  prepare_probes(probes, first, last, me, ranks, read);
  if (ranks == 1) return;
  wire::Writer w;
  for (std::size_t i = first + me; i < last; i += ranks) put_probe(w, probes[i]);
  const std::vector<std::string> all = x.all_gather(w.take());
  for (std::size_t r = 0; r < ranks; ++r) {
    if (r == me) continue;
    wire::Reader rd(all[r]);
    for (std::size_t i = first + r; i < last; i += ranks) get_probe(rd, probes[i]);
  }
}

int search(const SearchOptions& o, const GlobalOptions& global, MpiRanks& ranks);

int run_search(const SearchOptions& o, const GlobalOptions& global) {
  if (o.manifest.empty() == o.probes.empty()) {
    throw Error(ErrorKind::kUsage, "search: give the probes either as --probes or as --manifest");
  }
  if (o.gallery.empty() == o.shards.empty()) {
    throw Error(ErrorKind::kUsage, "search: give the gallery either as --gallery or as --shards");
  }
  MpiRanks ranks;
  return run_on_ranks(ranks, [&] { return search(o, global, ranks); });
}

int search(const SearchOptions& o, const GlobalOptions& global, MpiRanks& ranks) {
  const Clock::time_point t_total = Clock::now();
  ShardExchange& x = ranks.exchange();
  const bool sharded = !o.shards.empty();
  const bool writer = ranks.rank() == 0;
  std::vector<SearchProbe> probes = probe_list(o);
  const std::unique_ptr<Matcher> matcher = make_cli_matcher(o.match, global);
  Clock::time_point t0 = Clock::now();
  LoadedGallery gallery;
  std::string gallery_name = o.gallery;
  double streamed_ms = 0;  // sharded and streamed: the matcher's setup inside the load
  if (sharded) {
    const std::vector<std::filesystem::path> files = shard_files(o.shards);
    gallery_name = files.front().string();
    // A damaged shard shows here (at load, or while streamed into the matcher), before any
    // result, on every rank at once (agree).
    agree(x, failure_of("rank " + std::to_string(ranks.rank()) + ": ", [&] {
            const bool scans = matcher_needs_scans(o.match.matcher);
            if (matcher->streams_templates() && !scans) {
              const Clock::time_point t1 = Clock::now();
              gallery = prepare_shards_streamed(files, ranks.rank(), ranks.size(), *matcher);
              streamed_ms = ms_since(t1);
            } else {
              gallery = load_shards(files, ranks.rank(), ranks.size(), scans);
              matcher->prepare(gallery.items());
            }
          }));
    // Fault injection for the tests: MPUFACE_TEST_EXIT_RANK=r ends rank r here without a word,
    // as a rank that crashes would; the job must end non-zero with no results file.
    if (const char* r = std::getenv("MPUFACE_TEST_EXIT_RANK");
        r && ranks.size() > 1 && std::atoi(r) == ranks.rank()) {
      std::_Exit(9);
    }
  }
  double load_ms = ms_since(t0), setup_ms = streamed_ms;
  load_ms -= setup_ms;  // sharded: loading and setup were timed together, streaming's apart
  if (!sharded) {
    PreparedGallery opened = open_prepared_gallery(o.gallery, *matcher, o.match.matcher);
    gallery = std::move(opened.gallery);
    load_ms = opened.load_ms;
    setup_ms = opened.setup_ms;
  }
  const std::string partial = o.out + ".partial";
  std::ofstream out;
  if (writer) {
    out.open(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(ErrorKind::kIo, partial + ": cannot create the results file");
  }
  IdentifySettings settings;
  // Enough subjects for the decision's score, which reads the next candidates (probe_norm.hpp):
  // the first ones are those of a search of every subject.
  settings.top_k = o.top_k == 0 ? 0 : std::max(o.top_k, settings.probe_norm.others + 1);
  settings.icp = icp_settings(o.match);
  settings.norm = o.norm;
  const std::optional<GalleryCalibration> calibration =
      decision_calibration(gallery_name, matcher->name(), settings);
  const std::size_t batch = o.batch == 0 ? probes.size() : o.batch;
  const ScanReadOptions read = scan_read_options(o.match.read);
  double prepare_ms = 0, match_ms = 0;
  std::size_t failed = 0, mates = 0, matches = 0;
  std::optional<ProgressBar> progress;
  if (writer) progress.emplace("search", probes.size());
  // The whole gallery's templates and subjects (every rank's shards).
  std::size_t templates = gallery.size();
  std::set<std::string> subject_set(gallery.subjects.begin(), gallery.subjects.end());
  if (sharded) {
    wire::Writer w;
    w.put<std::uint64_t>(gallery.size());
    w.put<std::uint64_t>(subject_set.size());
    for (const std::string& s : subject_set) w.put_string(s);
    templates = 0;
    for (const std::string& bytes : x.all_gather(w.take())) {
      wire::Reader r(bytes);
      templates += r.get<std::uint64_t>();
      const auto n = r.get<std::uint64_t>();
      for (std::uint64_t k = 0; k < n; ++k) subject_set.insert(r.get_string());
    }
  }
  for (std::size_t first = 0; first < probes.size(); first += batch) {
    const std::size_t last = std::min(probes.size(), first + batch);
    t0 = Clock::now();
    prepare_batch(probes, first, last, read, x);
    prepare_ms += ms_since(t0);
    std::vector<std::size_t> ok;
    std::vector<ProbeFrames> frames;
    for (std::size_t i = first; i < last; ++i) {
      if (!probes[i].prepared) continue;
      ok.push_back(i);
      frames.push_back(probes[i].frame_ptrs());
      matches += frames.back().size() * templates;
    }
    t0 = Clock::now();
    const std::vector<std::vector<Candidate>> ranked =
        sharded ? identify_batch_sharded(*matcher, gallery, frames, settings, x)
                : identify_batch_frames(*matcher, gallery, frames, settings);
    match_ms += ms_since(t0);
    std::size_t next = 0;
    for (std::size_t i = first; i < last; ++i) {
      static const std::vector<Candidate> kNone;
      const bool searched = next < ok.size() && ok[next] == i;
      const std::vector<Candidate>& r = searched ? ranked[next++] : kNone;
      const IdentifyDecision d = identify_decision(r, calibration, settings);
      failed += searched ? 0 : 1;
      mates += searched && d.mate_found ? 1 : 0;
      if (writer) {
        out << probe_line(probes[i], r, d, o.top_k)
                   .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
            << '\n';
      }
      probes[i].frames.clear();  // the batch's scans are not needed any more
    }
    if (!writer) continue;
    out.flush();
    if (!out) throw Error(ErrorKind::kIo, partial + ": write failed");
    progress->update(last);
  }
  if (!writer) return failed > 0 ? kExitSomeProbesFailed : 0;
  progress->finish();
  out.close();
  std::error_code ec;
  std::filesystem::rename(partial, o.out, ec);
  if (ec) throw Error(ErrorKind::kIo, o.out + ": cannot rename " + partial + ": " + ec.message());

  const double total_ms = ms_since(t_total);
  const std::size_t searched = probes.size() - failed;
  const std::size_t subjects = subject_set.size();
  const std::string source = sharded ? o.shards : o.gallery;
  const double matches_per_s = match_ms > 0 ? 1000.0 * static_cast<double>(matches) / match_ms : 0;
  const double probes_per_s = total_ms > 0 ? 1000.0 * static_cast<double>(searched) / total_ms : 0;
  if (o.match.json) {
    const nlohmann::json summary = {{"probes", probes.size()},
                                    {"searched", searched},
                                    {"failed", failed},
                                    {"mates_found", mates},
                                    {"gallery", o.gallery},
                                    {"templates", gallery.size()},
                                    {"subjects", subjects},
                                    {"matcher", matcher->name()},
                                    {"device_bytes", matcher->gallery_bytes()},
                                    {"out", o.out},
                                    {"batch", batch},
                                    {"matches", matches},
                                    {"matches_per_s", matches_per_s},
                                    {"probes_per_s", probes_per_s},
                                    {"calibrated", calibration.has_value()},
                                    {"timings_ms",
                                     {{"total", total_ms},
                                      {"load", load_ms},
                                      {"matcher_setup", setup_ms},
                                      {"prepare", prepare_ms},
                                      {"match", match_ms}}}};
    std::printf("%s\n", summary.dump(2).c_str());
  } else {
    std::printf("searched %zu of %zu probes against %zu templates of %zu subjects (%s) in %.1f s\n",
                searched, probes.size(), templates, subjects, source.c_str(), total_ms / 1000.0);
    std::printf("mates found for %zu; %zu could not be searched (their lines hold the error)\n",
                mates, failed);
    std::printf(
        "probes prepared in %.1f s, %zu matches in %.1f s (%.0f matches/s, batches of %zu), "
        "gallery load %.0f ms, matcher setup %.0f ms; %.1f probes/s\n",
        prepare_ms / 1000.0, matches, match_ms / 1000.0, matches_per_s, batch, load_ms, setup_ms,
        probes_per_s);
    std::printf("results: %s\n", o.out.c_str());
  }
  return failed > 0 ? kExitSomeProbesFailed : 0;
}

}  // namespace

void add_search_command(CLI::App& app, const GlobalOptions& global, Handler& handler) {
  auto* cmd = app.add_subcommand(
      "search",
      "Identify many probes against the gallery (batch 1:N).\n"
      "The gallery is loaded once; the probes are prepared in parallel and matched a batch at a "
      "time, each batch in one launch. OUT gets one JSON line a probe: {\"probe\", "
      "\"candidates\", \"decision\", \"quality\", ...} as `identify --json` reports them, or "
      "{\"probe\", \"error\"} for a probe that could not be read or prepared. --manifest takes "
      "every row whose role is not gallery (paths relative to the manifest).\n"
      "Sharded: `mpirun -np R mpuface search --shards DIR ...` over the files of `gallery shard` "
      "(rank r opens shards r, r + R, ...): the same results as one process over the merged "
      "gallery; rank 0 writes OUT. Without mpirun, one process searches every shard.\n"
      "Exit status: 0 every probe searched, 12 some could not be (the others were; errors of "
      "the whole run keep their codes).");
  auto o = std::make_shared<SearchOptions>();
  cmd->add_option("--gallery", o->gallery, "Gallery database");
  cmd->add_option("--shards", o->shards, "A folder of the shards of one gallery (gallery shard)");
  cmd->add_option("--probes", o->probes, "Probe scan files")->expected(1, -1);
  cmd->add_option("--manifest", o->manifest, "A dataset manifest (manifest.csv): its probe rows");
  cmd->add_option("--out", o->out, "Results, one JSON line a probe (JSON Lines)")->required();
  cmd->add_option("-k,--top", o->top_k, "Candidates a probe (0 = all subjects)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--batch", o->batch, "Probes a batch (0 = all in one)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  add_match_cli_options(cmd, o->match);
  add_normalise_option(cmd, o->norm);
  cmd->callback(
      [&global, &handler, o] { handler = [&global, o] { return run_search(*o, global); }; });
}

}  // namespace mpuface::cli
