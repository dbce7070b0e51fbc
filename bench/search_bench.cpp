// identify_batch_frames (identify/identify.hpp) over a whole probe set in one process: the
// in-process figure that `mpuface search` (host/cli/cmd_search.cpp) is compared with. The probes
// are prepared in parallel once, outside the timed loop (as search prepares them: a probe a
// thread); the loop matches them against the gallery B probes a batch.
//
//   MPUFACE_SEARCH_GALLERY=G.db MPUFACE_SEARCH_MANIFEST=M.csv build/bin/mpuface_bench
//     --benchmark_filter=IdentifyBatch
//
// With both variables: that gallery (loaded as the CLI loads it) and every row of the manifest
// whose role is not gallery (those that prepare). Without them: 8 built-in subjects (gavabdb
// preset, seed 9) enrolled in memory, and their frontal2 and sonrisa captures.
// BM_IdentifyBatch/B (0: all probes in one batch): matches_per_s (pairs of probe frame and
// template), probes_per_s of the matching, prepare_s (the probes' preparation, wall, once).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "enroll/enroll.hpp"
#include "face/probe.hpp"
#include "identify/identify.hpp"
#include "match/matcher.hpp"
#include "mpuface/error.hpp"
#include "mpuface/manifest.hpp"
#include "mpuface/scan_io.hpp"
#include "store/gallery_load.hpp"
#include "synth/capture.hpp"
#include "synth/face_model.hpp"

namespace {

using namespace mpuface;  // NOLINT

struct Workload {
  LoadedGallery gallery;
  std::vector<PreparedProbe> probes;  // those that prepared
  std::size_t failed = 0;
  double prepare_s = 0;
  std::string label;
};

const char* env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

std::vector<Scan> builtin_probes(LoadedGallery& g) {
  const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
  const auto capture = [&](int s, const char* category) {
    return synth::capture_scan(model, synth::make_preset("gavabdb"), 9, s, category).scan;
  };
  std::vector<Scan> probes;
  for (int s = 1; s <= 8; ++s) {
    EnrollResult e = build_template(capture(s, "frontal1"), "frontal1.ply", 0);
    g.templates.push_back(std::move(e.tmpl));
    g.subjects.push_back("cara" + std::to_string(s));
    g.template_ids.push_back(s);
    g.sources.push_back("frontal1.ply");
    probes.push_back(capture(s, "frontal2"));
    probes.push_back(capture(s, "sonrisa"));
  }
  g.name = "built-in, 8 subjects";
  return probes;
}

const Workload& workload() {
  static const std::unique_ptr<Workload> w = [] {
    auto out = std::make_unique<Workload>();
    const char* db = env("MPUFACE_SEARCH_GALLERY");
    const char* manifest = env("MPUFACE_SEARCH_MANIFEST");
    std::vector<std::filesystem::path> paths;
    std::vector<Scan> raws;
    if (db && manifest) {
      out->gallery = load_gallery(GalleryStore::open(db, false), false);
      const std::filesystem::path dir = std::filesystem::path(manifest).parent_path();
      for (const ManifestEntry& e : read_manifest(manifest).entries) {
        if (e.role != "gallery") paths.push_back(dir / e.path);
      }
      out->label = std::string(db) + ", " + std::to_string(paths.size()) + " probes";
    } else {
      raws = builtin_probes(out->gallery);
      out->label = out->gallery.name + ", " + std::to_string(raws.size()) + " probes";
    }
    const std::size_t n = db && manifest ? paths.size() : raws.size();
    std::vector<std::unique_ptr<PreparedProbe>> prepared(n);
    const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(dynamic, 1)
    for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n); ++i) {
      const auto k = static_cast<std::size_t>(i);
      try {
        const std::string name = paths.empty() ? "probe" : paths[k].string();
        prepared[k] = std::make_unique<PreparedProbe>(
            prepare_probe(paths.empty() ? raws[k] : read_scan(name), name));
      } catch (const Error&) {
        // not identifiable (a profile, say): left out, counted
      }
    }
    out->prepare_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (auto& p : prepared) {
      if (p) {
        out->probes.push_back(std::move(*p));
      } else {
        ++out->failed;
      }
    }
    return out;
  }();
  return *w;
}

void BM_IdentifyBatch(benchmark::State& state) {
  const Workload& w = workload();
  const std::unique_ptr<Matcher> matcher = make_matcher("adaptive");
  matcher->prepare(w.gallery.items());
  std::vector<ProbeFrames> frames;
  std::size_t matches = 0;
  for (const PreparedProbe& p : w.probes) {
    frames.push_back(p.frames());
    matches += frames.back().size() * w.gallery.size();
  }
  IdentifySettings settings;
  settings.top_k = 0;  // every subject, as identify and search rank them
  const auto b = static_cast<std::size_t>(state.range(0));
  const std::size_t batch = b == 0 ? frames.size() : b;
  const auto run = [&] {
    std::size_t ranked = 0;
    for (std::size_t first = 0; first < frames.size(); first += batch) {
      const std::vector<ProbeFrames> part(
          frames.begin() + static_cast<std::ptrdiff_t>(first),
          frames.begin() + static_cast<std::ptrdiff_t>(std::min(frames.size(), first + batch)));
      ranked += identify_batch_frames(*matcher, w.gallery, part, settings).size();
    }
    return ranked;
  };
  // Warm-up: the program build and the first launch stay outside the timed loop.
  if (!frames.empty()) identify_batch_frames(*matcher, w.gallery, {frames.front()}, settings);
  for (auto _ : state) benchmark::DoNotOptimize(run());
  const double n = static_cast<double>(state.iterations());
  state.counters["matches_per_s"] =
      benchmark::Counter(static_cast<double>(matches) * n, benchmark::Counter::kIsRate);
  state.counters["probes_per_s"] =
      benchmark::Counter(static_cast<double>(frames.size()) * n, benchmark::Counter::kIsRate);
  state.counters["probes"] = static_cast<double>(frames.size());
  state.counters["failed"] = static_cast<double>(w.failed);
  state.counters["templates"] = static_cast<double>(w.gallery.size());
  state.counters["prepare_s"] = w.prepare_s;
  state.SetLabel(w.label);
}
BENCHMARK(BM_IdentifyBatch)
    ->Arg(64)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);

}  // namespace
