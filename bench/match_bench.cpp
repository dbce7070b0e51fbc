// Matching costs: the C++ SDF sampler, one ICP iteration, ms per match for every
// matcher on the same pairs, 1:N throughput at N = 100 / 1,000 / 10,000, and peak memory.
// Faces: the built-in model and, when ../shared/data/sfm3448 is present, sfm3448 (its synthetic
// identities are what the 1:N figures use, as the issue asks; the built-in face otherwise).
// Probes are other captures (frontal2) through prepare_probe, templates the frontal1 captures.
#include <benchmark/benchmark.h>
#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <random>
#include <string>

#include "bake/bake.hpp"
#include "enroll/enroll.hpp"
#include "face/probe.hpp"
#include "match/matchers.hpp"
#include "synth/capture.hpp"

namespace {

using namespace mpuface;

constexpr int kSubjects = 4;  // distinct identities a source (templates and probes)
constexpr std::uint64_t kSeed = 11;

bool have_sfm() {
  return std::filesystem::exists(std::string(MPUFACE_SHARED_DATA "/sfm3448") + "/model.json");
}

enum Source { kBuiltin = 0, kSfm = 1, kPreferred = 2 };  // kPreferred: sfm3448 when present

struct Faces {
  std::string name;
  std::vector<EnrollResult> enrolled;  // subjects 1..kSubjects, frontal1
  std::vector<Scan> probes;            // the same subjects, frontal2, prepared
  std::vector<GalleryItem> items() const {
    std::vector<GalleryItem> v;
    for (const EnrollResult& e : enrolled) v.push_back({&e.tmpl, &e.registered});
    return v;
  }
};

Faces build_faces(bool sfm) {
  Faces f;
  f.name = sfm ? "sfm3448" : "builtin";
  const synth::FaceModel model = synth::subdivide(
      sfm ? synth::load_fmm(MPUFACE_SHARED_DATA "/sfm3448") : synth::builtin_face_model());
  const synth::Preset preset = synth::make_preset("gavabdb");
  for (int s = 1; s <= kSubjects; ++s) {
    const Scan gallery = synth::capture_scan(model, preset, kSeed, s, "frontal1").scan;
    f.enrolled.push_back(build_template(gallery, "frontal1", 0));
    const Scan probe = synth::capture_scan(model, preset, kSeed, s, "frontal2").scan;
    f.probes.push_back(prepare_probe(probe, "frontal2").scan);
  }
  return f;
}

const Faces* faces(Source source) {
  const bool sfm = source == kSfm || (source == kPreferred && have_sfm());
  if (sfm && !have_sfm()) return nullptr;
  static std::map<bool, Faces> cache;
  auto it = cache.find(sfm);
  if (it == cache.end()) it = cache.emplace(sfm, build_faces(sfm)).first;
  return &it->second;
}

// Wall time summed over the timed iterations: the counters below divide it per item, in plain
// units (Google Benchmark's kInvert counters would print seconds).
struct Wall {
  std::chrono::steady_clock::duration total{};
  template <class F>
  void time(F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    total += std::chrono::steady_clock::now() - t0;
  }
  double ns() const { return std::chrono::duration<double, std::nano>(total).count(); }
};

void peak_memory(benchmark::State& state) {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  state.counters["peak_rss_mb"] = static_cast<double>(u.ru_maxrss) / 1024.0;
}

const Faces* faces_or_skip(benchmark::State& state, Source source) {
  const Faces* f = faces(source);
  if (!f) state.SkipWithError("sfm3448 is not present at ../shared/data/sfm3448");
  return f;
}

// --- C++ SDF sample: trilinear value + analytic gradient (gallery/bake/sampler.cpp) ----------
// Points near the surface (registered scan points moved up to +-2 mm along their normals, 8
// passes), in the scan's order (as a probe visits them: neighbours share cache lines and take the
// same branches) or shuffled (Args: OpenMP threads, shuffled). CPU time is the process's.
void BM_MatchSdfSample(benchmark::State& state, Source source) {
  const Faces* f = faces_or_skip(state, source);
  if (!f) return;
  const EnrollResult& e = f->enrolled[0];
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> off(-2.0f, 2.0f);
  std::vector<Eigen::Vector3f> pts;
  for (int rep = 0; rep < 8; ++rep) {
    for (std::size_t i = 0; i < e.registered.points.size(); ++i) {
      pts.push_back(e.registered.points[i] + off(rng) * e.registered.normals[i]);
    }
  }
  if (state.range(1)) std::shuffle(pts.begin(), pts.end(), rng);
  const int threads = static_cast<int>(state.range(0));
  const auto n = static_cast<std::ptrdiff_t>(pts.size());
  std::size_t valid = 0;
  Wall wall;
  for (auto _ : state) {
    wall.time([&] {
      std::size_t v = 0;
      float sum = 0;
#pragma omp parallel for num_threads(threads) reduction(+ : v, sum) schedule(static)
      for (std::ptrdiff_t i = 0; i < n; ++i) {
        const TemplateSample s = sample(e.tmpl.grid, pts[static_cast<std::size_t>(i)]);
        v += s.valid ? 1 : 0;
        sum += s.value + s.gradient.x();
      }
      benchmark::DoNotOptimize(sum);
      valid = v;
    });
  }
  state.counters["ns_per_sample"] = wall.ns() / (static_cast<double>(n) * state.iterations());
  state.counters["samples"] = static_cast<double>(n);
  state.counters["valid_share"] = static_cast<double>(valid) / static_cast<double>(n);
  state.counters["template_kb"] = static_cast<double>(e.tmpl.grid.payload_bytes()) / 1024.0;
  peak_memory(state);
}
BENCHMARK_CAPTURE(BM_MatchSdfSample, builtin, kBuiltin)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "shuffled"})
    ->UseRealTime()
    ->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_MatchSdfSample, sfm3448, kSfm)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "shuffled"})
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// Makes and prepares a matcher; SkipWithError (and nullptr) when it is not available here.
std::unique_ptr<Matcher> matcher_or_skip(benchmark::State& state, const std::string& name,
                                         const std::vector<GalleryItem>& items, int threads) {
  try {
    std::unique_ptr<Matcher> m = make_matcher(name, {"", threads});
    m->prepare(items);
    return m;
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
}

// --- One ICP iteration of one pair (the pair's loop on Arg OpenMP threads) ---------------------
// Stopping is switched off so that every match runs exactly max_iterations iterations.
void BM_MatchIcpIteration(benchmark::State& state, const char* name) {
  const Faces* f = faces_or_skip(state, kPreferred);
  if (!f) return;
  const int threads = static_cast<int>(state.range(0));
  const std::unique_ptr<Matcher> m = matcher_or_skip(state, name, f->items(), threads);
  if (!m) return;
  IcpSettings s;
  s.max_iterations = 10;
  s.min_translation_mm = 0;
  s.min_rotation_rad = 0;
  MatchResult r;
  Wall wall;
  for (auto _ : state) {
    wall.time([&] { r = m->match(f->probes[0], 0, Eigen::Isometry3d::Identity(), s); });
  }
  const double iterations = static_cast<double>(r.iterations) * state.iterations();
  const double points = static_cast<double>(f->probes[0].points.size());
  state.counters["iterations"] = r.iterations;
  state.counters["us_per_iteration"] = wall.ns() * 1e-3 / iterations;
  state.counters["ns_per_point_eval"] = wall.ns() / (iterations * points);
  state.counters["probe_points"] = points;
  peak_memory(state);
}
BENCHMARK_CAPTURE(BM_MatchIcpIteration, adaptive_cpu, "adaptive-cpu")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_MatchIcpIteration, kdtree, "kdtree")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// --- ms per match, every matcher on the same pairs (all probes x all templates) ----------------
// match_batch with default IcpSettings on 2 threads; the same pairs for every capture.
void BM_MatchPerMatch(benchmark::State& state, const char* name) {
  const Faces* f = faces_or_skip(state, kPreferred);
  if (!f) return;
  const std::unique_ptr<Matcher> m = matcher_or_skip(state, name, f->items(), 2);
  if (!m) return;
  std::vector<const Scan*> probes;
  std::vector<MatchPair> pairs;
  double points = 0;
  for (std::size_t p = 0; p < f->probes.size(); ++p) {
    probes.push_back(&f->probes[p]);
    points += static_cast<double>(f->probes[p].points.size());
    for (std::size_t i = 0; i < f->enrolled.size(); ++i) {
      pairs.push_back({p, i, Eigen::Isometry3d::Identity()});
    }
  }
  double iterations = 0;
  Wall wall;
  for (auto _ : state) {
    std::vector<MatchResult> r;
    wall.time([&] { r = m->match_batch(probes, pairs, {}); });
    iterations = 0;
    for (const MatchResult& x : r) iterations += x.iterations;
  }
  const auto npairs = static_cast<double>(pairs.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * pairs.size()));
  state.counters["ms_per_match"] = wall.ns() * 1e-6 / (npairs * state.iterations());
  state.counters["pairs"] = npairs;
  state.counters["mean_iterations"] = iterations / npairs;
  state.counters["probe_points"] = points / static_cast<double>(f->probes.size());
  peak_memory(state);
}
#define MPUFACE_PER_MATCH(id, name)             \
  BENCHMARK_CAPTURE(BM_MatchPerMatch, id, name) \
      ->Unit(benchmark::kMillisecond)           \
      ->UseRealTime()                           \
      ->MeasureProcessCPUTime()
MPUFACE_PER_MATCH(adaptive_cpu, "adaptive-cpu");
MPUFACE_PER_MATCH(kdtree, "kdtree");
MPUFACE_PER_MATCH(kdtree_point_to_point, "kdtree-point-to-point");
MPUFACE_PER_MATCH(embree_closest, "embree-closest");  // embree_matcher.cpp (another file)
MPUFACE_PER_MATCH(embree_ray, "embree-ray");
MPUFACE_PER_MATCH(adaptive, "adaptive");  // OpenCL (adaptive_ocl.cpp)

// --- 1:N: one probe against N templates, one match_batch ---------------------------------------
// N > the distinct identities: the templates are repeated as distinct copies (their own memory,
// so the caches see N different templates, ~150 KB each: 1.5 GB at N = 10,000).
void BM_MatchOneToN(benchmark::State& state, const char* name) {
  const Faces* f = faces_or_skip(state, kPreferred);
  if (!f) return;
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<Template> copies;
  copies.reserve(n);
  for (std::size_t i = 0; i < n; ++i) copies.push_back(f->enrolled[i % f->enrolled.size()].tmpl);
  std::vector<GalleryItem> items;
  for (const Template& t : copies) items.push_back({&t, nullptr});
  const std::unique_ptr<Matcher> m = matcher_or_skip(state, name, items, 2);
  if (!m) return;
  std::vector<MatchPair> pairs;
  for (std::size_t i = 0; i < n; ++i) pairs.push_back({0, i, Eigen::Isometry3d::Identity()});
  const std::vector<const Scan*> probes = {&f->probes[0]};
  Wall wall;
  for (auto _ : state) {
    wall.time([&] { benchmark::DoNotOptimize(m->match_batch(probes, pairs, {})); });
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
  state.counters["matches_per_s"] =
      static_cast<double>(n) * state.iterations() / (wall.ns() * 1e-9);
  state.counters["distinct"] = static_cast<double>(f->enrolled.size());
  state.counters["sfm3448"] = f->name == "sfm3448" ? 1 : 0;
  state.counters["probe_points"] = static_cast<double>(f->probes[0].points.size());
  peak_memory(state);
}
#define MPUFACE_ONE_TO_N(id, name)            \
  BENCHMARK_CAPTURE(BM_MatchOneToN, id, name) \
      ->Arg(100)                              \
      ->Arg(1000)                             \
      ->Arg(10000)                            \
      ->Unit(benchmark::kMillisecond)         \
      ->UseRealTime()                         \
      ->MeasureProcessCPUTime()
MPUFACE_ONE_TO_N(adaptive_cpu, "adaptive-cpu");
MPUFACE_ONE_TO_N(adaptive, "adaptive");

}  // namespace
