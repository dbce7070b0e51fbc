// The Embree baselines against the kd-tree and the adaptive (SDF) correspondences:
// the BVH build per gallery item, ns per correspondence of each query on one thread, and ms per
// match of embree-closest, embree-ray, kdtree and adaptive-cpu on the same pairs with 2 threads.
// Faces: the built-in model; templates from the frontal1 captures of subjects 1 and 2, probes
// from their frontal2 captures through prepare_probe (canonical frame, upper face, ~2 mm spacing).
// Pairs: both probes x both templates (2 genuine, 2 impostor), from the identity pose.
// Run: build/bin/mpuface_bench --benchmark_filter=Embree --benchmark_repetitions=5
//        --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
// (interleaved repetitions share the machine's load evenly; the "min" rows are the figures).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "embree/embree_mesh.hpp"
#include "embree/embree_scene.hpp"
#include "enroll/enroll.hpp"
#include "face/probe.hpp"
#include "match/matchers.hpp"
#include "registration/kdtree_correspondence.hpp"
#include "synth/capture.hpp"

namespace {

using namespace mpuface;

constexpr int kSubjects = 2;
// Seed 9: both frontal2 probes get a sound landmark frame (0.8-10 deg from their templates'). With
// seed 11, subject 1's frontal2 frame is ~30 deg off and no matcher recovers it.
constexpr std::uint64_t kSeed = 9;

struct Faces {
  std::vector<EnrollResult> enrolled;  // subjects 1..kSubjects, frontal1
  std::vector<Scan> probes;            // the same subjects, frontal2, prepared
};

const Faces& faces() {
  static const Faces f = [] {
    Faces out;
    const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
    const synth::Preset preset = synth::make_preset("gavabdb");
    for (int s = 1; s <= kSubjects; ++s) {
      out.enrolled.push_back(build_template(
          synth::capture_scan(model, preset, kSeed, s, "frontal1").scan, "frontal1", 0));
      out.probes.push_back(
          prepare_probe(synth::capture_scan(model, preset, kSeed, s, "frontal2").scan, "frontal2")
              .scan);
    }
    return out;
  }();
  return f;
}

// The fastest repetition: on a shared 2-core machine the least disturbed one.
double fastest(const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
}

// --- the BVH of one registered gallery scan (RTC_BUILD_QUALITY_HIGH, robust) -------------------
// embree_kb: what Embree holds for one mesh (its memory monitor on a device of its own);
// arrays_kb: EmbreeMesh's own vertex, index and normal copies.
std::atomic<std::int64_t> embree_bytes{0};
bool count_bytes(void*, ssize_t bytes, bool) {
  embree_bytes += bytes;
  return true;
}

void BM_EmbreeSceneBuild(benchmark::State& state) {
  const Scan& mesh = faces().enrolled[0].registered;
  const auto device = std::make_shared<synth::EmbreeDevice>();
  rtcSetDeviceMemoryMonitorFunction(device->get(), &count_bytes, nullptr);
  std::size_t kept = 0;
  for (auto _ : state) {
    const EmbreeMesh m(mesh, "bench", device);
    kept = m.triangles();
    benchmark::DoNotOptimize(kept);
  }
  const std::int64_t before = embree_bytes;
  {
    const EmbreeMesh m(mesh, "bench", device);
    state.counters["embree_kb"] = static_cast<double>(embree_bytes - before) / 1024.0;
  }
  rtcSetDeviceMemoryMonitorFunction(device->get(), nullptr, nullptr);
  state.counters["arrays_kb"] =
      static_cast<double>(12 * (mesh.points.size() + kept + mesh.normals.size())) / 1024.0;
  state.counters["triangles"] = static_cast<double>(kept);
  state.counters["vertices"] = static_cast<double>(mesh.points.size());
}
BENCHMARK(BM_EmbreeSceneBuild)->Unit(benchmark::kMillisecond)->UseRealTime();

// --- ns per correspondence, one thread -----------------------------------------------------
// The genuine probe's points and normals, each query over all of them, at the start pose
// (identity, as the first ICP iteration sees them: this pair's landmark frames are 10 deg apart,
// points up to ~10 mm off) with Arg 0, and at the converged kd-tree pose (the later iterations:
// within a few tenths of a mm) with Arg 1; radius 10 mm (the default tolerance_start_mm, which
// the Embree matchers search within). CPU time: one thread.
enum Query { kKdTree, kClosest, kRay, kSdfSample };

void BM_EmbreeCorrespondence(benchmark::State& state, Query query) {
  const EnrollResult& e = faces().enrolled[0];
  const Scan& probe = faces().probes[0];
  const KdTree tree(e.registered.points);
  const KdTreeCorrespondence kd{&tree, &e.registered, true, false};
  const EmbreeMesh mesh(e.registered, "bench");
  const double radius = IcpSettings{}.tolerance_start_mm;
  const std::unique_ptr<Matcher> kdtree = make_kdtree_matcher();
  kdtree->prepare({GalleryItem{&e.tmpl, &e.registered}});
  const Eigen::Isometry3d pose =
      state.range(0) == 0 ? Eigen::Isometry3d::Identity()
                          : kdtree->match(probe, 0, Eigen::Isometry3d::Identity(), {}).pose;
  std::vector<Eigen::Vector3d> p, n;
  std::vector<Eigen::Vector3f> pf;
  for (std::size_t i = 0; i < probe.points.size(); ++i) {
    p.push_back(pose * probe.points[i].cast<double>());
    n.push_back(pose.linear() * probe.normals[i].cast<double>());
    pf.push_back(p.back().cast<float>());
  }
  std::size_t valid = 0;
  for (auto _ : state) {
    std::size_t v = 0;
    double sum = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      Correspondence c;
      switch (query) {
        case kKdTree:
          c = kd(p[i], n[i]);
          break;
        case kClosest:
          c = mesh.closest(p[i], radius);
          break;
        case kRay:
          c = mesh.ray(p[i], n[i], radius);
          break;
        case kSdfSample: {  // the sampler alone: adaptive-cpu's correspondence adds ~10 flops
          const TemplateSample s = sample(e.tmpl.grid, pf[i]);
          c.valid = s.valid;
          c.distance = s.value;
          break;
        }
      }
      v += c.valid ? 1 : 0;
      sum += c.distance;
    }
    benchmark::DoNotOptimize(sum);
    valid = v;
  }
  const auto count = static_cast<double>(p.size());
  state.counters["ns_per_query"] = benchmark::Counter(
      count * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["valid_share"] = static_cast<double>(valid) / count;
  state.counters["probe_points"] = count;
}
BENCHMARK_CAPTURE(BM_EmbreeCorrespondence, kdtree, kKdTree)
    ->Arg(0)
    ->Arg(1)
    ->ComputeStatistics("min", fastest);
BENCHMARK_CAPTURE(BM_EmbreeCorrespondence, embree_closest, kClosest)
    ->Arg(0)
    ->Arg(1)
    ->ComputeStatistics("min", fastest);
BENCHMARK_CAPTURE(BM_EmbreeCorrespondence, embree_ray, kRay)
    ->Arg(0)
    ->Arg(1)
    ->ComputeStatistics("min", fastest);
BENCHMARK_CAPTURE(BM_EmbreeCorrespondence, sdf_sample, kSdfSample)
    ->Arg(0)
    ->Arg(1)
    ->ComputeStatistics("min", fastest);

// --- ms per match on the same pairs, 2 threads ------------------------------------------------
// One match() at a time (run_icp spreads the probe over the OpenMP threads: Arg), default
// IcpSettings, every pair of probes x templates per benchmark iteration. 2 threads: wall time;
// 1 thread: CPU time, which a loaded machine disturbs less.
void BM_EmbreeMatchPerMatch(benchmark::State& state, const char* name) {
  const Faces& f = faces();
  const int threads = omp_get_max_threads();
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const std::unique_ptr<Matcher> m = make_matcher(name);
  std::vector<GalleryItem> items;
  for (const EnrollResult& e : f.enrolled) items.push_back({&e.tmpl, &e.registered});
  m->prepare(items);
  double iterations = 0, points = 0, genuine_rms = 0;
  int pairs = 0;
  for (auto _ : state) {
    iterations = 0;
    points = 0;
    genuine_rms = 0;
    pairs = 0;
    for (std::size_t p = 0; p < f.probes.size(); ++p) {
      for (std::size_t i = 0; i < items.size(); ++i) {
        const MatchResult r = m->match(f.probes[p], i, Eigen::Isometry3d::Identity(), {});
        iterations += r.iterations;
        points += static_cast<double>(f.probes[p].points.size());
        if (p == i) genuine_rms += std::sqrt(r.mse_mm2) / kSubjects;
        ++pairs;
      }
    }
  }
  omp_set_num_threads(threads);
  state.counters["ms_per_match"] = benchmark::Counter(
      pairs * 1e-3, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["mean_iterations"] = iterations / pairs;
  state.counters["ms_per_iteration"] =
      benchmark::Counter(iterations * 1e-3, benchmark::Counter::kIsIterationInvariantRate |
                                                benchmark::Counter::kInvert);
  state.counters["probe_points"] = points / pairs;
  state.counters["genuine_rms_mm"] = genuine_rms;
}

const bool kRegistered = [] {
  for (const char* name : {"embree-closest", "embree-ray", "kdtree", "adaptive-cpu"}) {
    const std::string base = std::string("BM_EmbreeMatchPerMatch/") + name;
    benchmark::RegisterBenchmark(base.c_str(), BM_EmbreeMatchPerMatch, name)
        ->Arg(1)
        ->Unit(benchmark::kMillisecond)
        ->ComputeStatistics("min", fastest);
    benchmark::RegisterBenchmark(base.c_str(), BM_EmbreeMatchPerMatch, name)
        ->Arg(2)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->ComputeStatistics("min", fastest);
  }
  return true;
}();

}  // namespace
