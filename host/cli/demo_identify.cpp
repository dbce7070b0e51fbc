// The demo's identification step: frontal2 and sonrisa (a second neutral capture and an
// expression) of every enrolled subject, prepared as probes and identified against the gallery
// in one batch with the default matcher ("adaptive", OpenCL), falling back to adaptive-cpu
// when the OpenCL matcher fails, so that the demo always finishes and says which one ran.
#include <cstdio>
#include <set>

#include <omp.h>

#include "cli/match_cli.hpp"
#include "mpuface/error.hpp"
#include "mpuface/manifest.hpp"
#include "mpuface/scan_io.hpp"

namespace mpuface::cli {

namespace {

struct DemoProbe {
  std::string subject, name;
  Scan scan;            // prepared; empty when preparation failed
  std::string failure;  // why (no landmarks, ...)
};

// Makes and prepares the matcher (timed apart: the OpenCL program build and upload are a
// once-a-gallery cost), then identifies every probe in one batch.
std::vector<std::vector<Candidate>> run_matcher(const std::string& name,
                                                const GlobalOptions& global,
                                                const LoadedGallery& gallery,
                                                const std::vector<const Scan*>& probes,
                                                double& setup_ms, double& match_ms) {
  Clock::time_point t0 = Clock::now();
  MatcherOptions mo;
  mo.device = global.device;
  const std::unique_ptr<Matcher> m = make_matcher(name, mo);
  m->prepare(gallery.items());
  setup_ms = ms_since(t0);
  t0 = Clock::now();
  std::vector<std::vector<Candidate>> out = identify_batch(*m, gallery, probes);
  match_ms = ms_since(t0);
  return out;
}

}  // namespace

bool demo_identification(const std::filesystem::path& dataset, const GalleryStore& store,
                         const GlobalOptions& global) {
  const LoadedGallery gallery = load_gallery(store, false);
  const std::set<std::string> enrolled(gallery.subjects.begin(), gallery.subjects.end());
  std::vector<DemoProbe> probes;
  for (const ManifestEntry& e : read_manifest(dataset / "manifest.csv").entries) {
    if ((e.category == "frontal2" || e.category == "sonrisa") && enrolled.count(e.subject)) {
      probes.push_back({e.subject, (dataset / e.path).string(), {}, {}});
    }
  }
  // Probe preparation (clean, landmarks, canonical upper face) is the slow part: one probe a
  // thread.
  const Clock::time_point t_prep = Clock::now();
  const auto n = static_cast<std::ptrdiff_t>(probes.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    DemoProbe& p = probes[static_cast<std::size_t>(i)];
    try {
      p.scan = prepare_probe(read_scan(p.name), p.name).scan;
    } catch (const std::exception& e) {  // nothing may escape an OpenMP region
      p.failure = e.what();
    }
  }
  const double prep_ms = ms_since(t_prep);
  std::vector<const Scan*> ready;
  std::vector<const DemoProbe*> ready_probes;
  for (const DemoProbe& p : probes) {
    if (!p.failure.empty()) {
      std::printf("   probe not usable: %s\n", p.failure.c_str());
      continue;
    }
    ready.push_back(&p.scan);
    ready_probes.push_back(&p);
  }

  std::string used = "adaptive";
  double setup_ms = 0, match_ms = 0;
  std::vector<std::vector<Candidate>> results;
  try {
    results = run_matcher(used, global, gallery, ready, setup_ms, match_ms);
  } catch (const std::exception& e) {  // Error, or anything the OpenCL runtime threw
    std::printf("   the OpenCL matcher 'adaptive' failed (%s); falling back to adaptive-cpu\n",
                e.what());
    used = "adaptive-cpu";
    results = run_matcher(used, global, gallery, ready, setup_ms, match_ms);
  }
  std::size_t hits = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const DemoProbe& p = *ready_probes[i];
    if (!results[i].empty() && results[i].front().subject == p.subject) {
      ++hits;
    } else if (!results[i].empty()) {
      std::printf("   rank-1 miss: %s (%s) -> %s, score %.3f\n", p.name.c_str(), p.subject.c_str(),
                  results[i].front().subject.c_str(), results[i].front().result.score);
    }
  }
  const double matches = static_cast<double>(ready.size() * gallery.size());
  std::printf(
      "   matcher %s: rank-1 %zu/%zu (%zu probes x %zu templates, %zu probes without landmarks); "
      "%.2f ms a match (%.0f ms for the batch, %.0f ms setup); probe preparation %.1f s (%d "
      "threads)\n",
      used.c_str(), hits, probes.size(), ready.size(), gallery.size(), probes.size() - ready.size(),
      matches > 0 ? match_ms / matches : 0.0, match_ms, setup_ms, prep_ms / 1000.0,
      omp_get_max_threads());
  return !ready.empty();
}

}  // namespace mpuface::cli
