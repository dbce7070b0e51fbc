// The OpenCL side of matching on the default device (MPUFACE_OPENCL_DEVICE, else the
// first GPU, else PoCL), on templates of the built-in synthetic face (subjects 1-4, frontal1)
// and a real probe: subject 1's frontal2 capture through prepare_probe (canonical frame, upper
// face, 2 mm resampling). Program builds and warm-up launches stay outside the timed loops.
//
// BM_OclSamplePoints: kernels/sample_points.cl, 2^20 points within +-2 mm of template 0's
//   surface, one launch + clFinish an iteration; ns_per_sample. BM_CppSamplePoints: the C++
//   sampler (the oracle) on the same points, one thread, for scale.
// BM_OclIcp1toN/N/L/lanes/blocks: "adaptive" match_batch of the probe against N gallery items
//   (the 4 templates repeated, each item its own copy in the device arena, so caches see N
//   distinct templates) with the kernel tuning (local size, lanes, blocks; 0 = the default).
//   items_per_second = matches/s (wall); ms_per_pair; ns_per_eval = wall time a point-eval (a
//   probe point sampled and accumulated once, over every ICP pass and the final statistics
//   pass); cpu_ns_per_eval = process CPU time a point-eval (the driver's threads included) and
//   cpu_matches_per_s = the matches/s that rate gives on all cores: the figures that hold up on
//   a shared, loaded machine; iterations = mean ICP iterations; gallery_MB = the templates'
//   8^3 payload, device_MB = the device arena (aproned bricks); prepare_s = prepare().
// BM_OclIcpManyProbes: 4 probes (subjects 1-4, frontal2) x 250 items in one launch.
// BM_OclIcpOnePair: match() of one pair (the latency of a batch of one).
// BM_AdaptiveCpu1toN/N: adaptive-cpu's match_batch (OpenMP, a thread a pair) on the same pairs.
#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <memory>
#include <random>
#include <thread>
#include <tuple>
#include <utility>

#include "enroll/enroll.hpp"
#include "face/probe.hpp"
#include "match/adaptive_ocl.hpp"
#include "match/matchers.hpp"
#include "synth/capture.hpp"
#include "template_apron.h"

namespace {

// ::cl (the OpenCL C++ bindings) and mpuface::cl both exist: the latter is always qualified.
using namespace mpuface;  // NOLINT

constexpr int kSubjects = 4;
constexpr std::uint64_t kSeed = 9;

const synth::FaceModel& model() {
  static const synth::FaceModel m = synth::subdivide(synth::builtin_face_model());
  return m;
}

Scan capture(int subject, const std::string& category) {
  return synth::capture_scan(model(), synth::make_preset("gavabdb"), kSeed, subject, category).scan;
}

const std::vector<EnrollResult>& enrolled() {
  static const std::vector<EnrollResult> all = [] {
    std::vector<EnrollResult> v;
    for (int s = 1; s <= kSubjects; ++s) {
      v.push_back(build_template(capture(s, "frontal1"), "frontal1.ply", 0));
    }
    return v;
  }();
  return all;
}

const std::vector<Scan>& probes() {
  static const std::vector<Scan> all = [] {
    std::vector<Scan> v;
    for (int s = 1; s <= kSubjects; ++s)
      v.push_back(prepare_probe(capture(s, "frontal2"), "p").scan);
    return v;
  }();
  return all;
}

std::vector<GalleryItem> gallery(std::size_t n) {
  std::vector<GalleryItem> items;
  for (std::size_t i = 0; i < n; ++i) {
    const EnrollResult& e = enrolled()[i % enrolled().size()];
    items.push_back({&e.tmpl, &e.registered});
  }
  return items;
}

// Point-evals of a batch: each ICP pass and the final statistics pass sample every point once.
double point_evals(const std::vector<const Scan*>& batch, const std::vector<MatchPair>& pairs,
                   const std::vector<MatchResult>& results, const IcpSettings& s) {
  double evals = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const MatchResult& r = results[i];
    const bool wasted = !r.converged && r.iterations < s.max_iterations;  // a pass that stopped
    evals += static_cast<double>(batch[pairs[i].probe]->points.size()) *
             (r.iterations + 1 + (wasted ? 1 : 0));
  }
  return evals;
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void run_batch(benchmark::State& state, const Matcher& m, const std::vector<const Scan*>& batch,
               const std::vector<MatchPair>& pairs) {
  const IcpSettings settings;
  std::vector<MatchResult> results = m.match_batch(batch, pairs, settings);  // warm-up
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    results = m.match_batch(batch, pairs, settings);
    benchmark::DoNotOptimize(results.data());
  }
  const double cpu = (process_cpu_seconds() - cpu0) / static_cast<double>(state.iterations());
  double iterations = 0;
  for (const MatchResult& r : results) iterations += r.iterations;
  const double n = static_cast<double>(pairs.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * pairs.size()));
  using C = benchmark::Counter;
  state.counters["ms_per_pair"] = C(n * 1e-3, C::kIsIterationInvariantRate | C::kInvert);
  const double evals = point_evals(batch, pairs, results, settings);
  // CPU time of the whole process (the driver's threads included) per point-eval, and the
  // matches/s that rate gives on all the machine's cores: figures that hold up on a loaded,
  // shared machine where wall time does not.
  state.counters["ns_per_eval"] = C(evals * 1e-9, C::kIsIterationInvariantRate | C::kInvert);
  state.counters["cpu_ns_per_eval"] = cpu * 1e9 / evals;
  state.counters["cpu_matches_per_s"] =
      static_cast<double>(std::thread::hardware_concurrency()) * n / cpu;
  state.counters["iterations"] = iterations / n;
  state.counters["points"] = static_cast<double>(batch[0]->points.size());
}

double& prepare_seconds() {
  static double s = 0;
  return s;
}

// The matcher of the last (gallery size, local size) asked for, kept across the calls Google
// Benchmark makes while it sizes the loop (a 10k-item prepare takes seconds).
const Matcher& ocl_matcher(std::size_t n, const OclIcpTuning& tuning = {}) {
  using Key = std::tuple<std::size_t, int, int, int>;
  static Key key{0, -1, -1, -1};
  static std::unique_ptr<Matcher> m;
  const Key want{n, tuning.local_size, tuning.lanes, tuning.blocks};
  if (!m || key != want) {
    m.reset();
    m = make_adaptive_ocl_matcher(MatcherOptions{}, tuning);
    const std::vector<GalleryItem> items = gallery(n);  // builds the templates the first time
    const auto t0 = std::chrono::steady_clock::now();
    m->prepare(items);
    prepare_seconds() =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    key = want;
  }
  return *m;
}

void BM_OclIcp1toN(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  OclIcpTuning tuning;
  tuning.local_size = static_cast<int>(state.range(1));
  tuning.lanes = static_cast<int>(state.range(2));
  tuning.blocks = static_cast<int>(state.range(3));
  const Matcher& m = ocl_matcher(n, tuning);
  std::vector<MatchPair> pairs;
  for (std::size_t i = 0; i < n; ++i) pairs.push_back({0, i, Eigen::Isometry3d::Identity()});
  run_batch(state, m, {&probes()[0]}, pairs);
  double bytes = 0, bricks = 0;
  for (const GalleryItem& item : gallery(n)) {
    const TemplateGrid& g = item.tmpl->grid;
    bytes += static_cast<double>(g.payload_bytes());
    bricks += static_cast<double>(g.brick_count());
  }
  state.counters["gallery_MB"] = bytes / 1e6;
  state.counters["device_MB"] = static_cast<double>(m.gallery_bytes()) / 1e6;
  state.counters["device_KB_a_template"] =
      static_cast<double>(m.gallery_bytes()) / 1024.0 / static_cast<double>(n);
  state.counters["prepare_s"] = prepare_seconds();
  state.counters["bricks"] = bricks / static_cast<double>(n);
  state.SetLabel(mpuface::cl::select_device("").name);
}
// Args: gallery size N, then the tuning (local size, lanes, blocks; 0 = the default).
BENCHMARK(BM_OclIcp1toN)
    ->Args({100, 0, 0, 0})
    ->Args({1000, 0, 0, 0})
    ->Args({10000, 0, 0, 0})
    ->Args({100, 1, 8, 1})
    ->Args({100, 1, 8, 2})
    ->Args({100, 1, 8, 4})
    ->Args({100, 1, 16, 1})
    ->Args({100, 1, 16, 4})
    ->Args({100, 2, 16, 2})
    ->Args({100, 1, 4, 4})
    ->Args({100, 16, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_OclIcpManyProbes(benchmark::State& state) {
  const Matcher& m = ocl_matcher(250);
  std::vector<const Scan*> batch;
  for (const Scan& p : probes()) batch.push_back(&p);
  std::vector<MatchPair> pairs;
  for (std::size_t p = 0; p < batch.size(); ++p) {
    for (std::size_t i = 0; i < 250; ++i) pairs.push_back({p, i, Eigen::Isometry3d::Identity()});
  }
  run_batch(state, m, batch, pairs);
}
BENCHMARK(BM_OclIcpManyProbes)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_OclIcpOnePair(benchmark::State& state) {
  const Matcher& m = ocl_matcher(1);
  run_batch(state, m, {&probes()[0]}, {MatchPair{0, 0, Eigen::Isometry3d::Identity()}});
}
BENCHMARK(BM_OclIcpOnePair)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_AdaptiveCpu1toN(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto m = make_adaptive_cpu_matcher();
  m->prepare(gallery(n));
  std::vector<MatchPair> pairs;
  for (std::size_t i = 0; i < n; ++i) pairs.push_back({0, i, Eigen::Isometry3d::Identity()});
  run_batch(state, *m, {&probes()[0]}, pairs);
}
BENCHMARK(BM_AdaptiveCpu1toN)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime();

// Points within +-2 mm of template 0's surface (its registered scan, jittered), fixed seed.
const std::vector<Eigen::Vector3f>& near_points() {
  static const std::vector<Eigen::Vector3f> pts = [] {
    const Scan& s = enrolled()[0].registered;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> jitter(-2.0f, 2.0f);
    std::vector<Eigen::Vector3f> out(1 << 20);
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] =
          s.points[i % s.points.size()] + Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng));
    }
    return out;
  }();
  return pts;
}

void BM_OclSamplePoints(benchmark::State& state) {
  const auto kind = static_cast<OclSamplerKind>(state.range(0));
  mpuface::cl::Runtime runtime(mpuface::cl::select_device(""));
  const OclTemplateArena arena(runtime, {&enrolled()[0].tmpl.grid}, true);
  OclSampler sampler(runtime, kind);
  sampler.set_points(near_points());
  sampler.run(arena, 0);  // warm-up: the driver finishes compiling on the first launch
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) sampler.run(arena, 0);
  const double cpu = (process_cpu_seconds() - cpu0) / static_cast<double>(state.iterations());
  using C = benchmark::Counter;
  const double n = static_cast<double>(near_points().size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * near_points().size()));
  state.counters["ns_per_sample"] = C(n * 1e-9, C::kIsIterationInvariantRate | C::kInvert);
  state.counters["cpu_ns_per_sample"] = cpu * 1e9 / n;
  state.SetLabel(runtime.device().name);
}
// 0: the mirror sampler (plain 4^3 bricks), 1: the ICP kernel's one-point sampler (aproned bricks),
// 2: its 8-lane sampler.
BENCHMARK(BM_OclSamplePoints)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CppSamplePoints(benchmark::State& state) {
  const TemplateGrid& g = enrolled()[0].tmpl.grid;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    float sum = 0;
    for (const Eigen::Vector3f& p : near_points()) sum += sample(g, p).value;
    benchmark::DoNotOptimize(sum);
  }
  const double cpu = (process_cpu_seconds() - cpu0) / static_cast<double>(state.iterations());
  state.counters["cpu_ns_per_sample"] = cpu * 1e9 / static_cast<double>(near_points().size());
  using C = benchmark::Counter;
  const double n = static_cast<double>(near_points().size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * near_points().size()));
  state.counters["ns_per_sample"] = C(n * 1e-9, C::kIsIterationInvariantRate | C::kInvert);
}
BENCHMARK(BM_CppSamplePoints)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
