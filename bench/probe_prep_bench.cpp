// prepare_probe (face/probe.hpp) on a 10,000-point capture: what identifying one depth-camera
// frame costs before any matching (checks and cleaning, the coarse MPU fit, landmarks, the
// canonical frame, the upper-face crop and the 2 mm resampling). The capture is the built-in
// face (and the Surrey Face Model, when the shared data folder holds it) through the synthetic
// scanner's kinect preset, thinned evenly to 10,000 points; set MPUFACE_PREP_SCAN=FILE to time a
// real capture instead (any format read_scan reads, as is). Single runs, repeated: the median is
// the figure (the target is under 300 ms on 2 cores).
//
//   build/bin/mpuface_bench --benchmark_filter=PrepareProbe
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "face/probe.hpp"
#include "geometry/preprocess.hpp"
#include "mpuface/scan_io.hpp"
#include "synth/capture.hpp"
#include "synth/face_model.hpp"

namespace {

using namespace mpuface;

constexpr std::size_t kPoints = 10000;

const char* scan_path() {
  const char* p = std::getenv("MPUFACE_PREP_SCAN");
  return p && *p ? p : nullptr;
}

// Exactly `target` of the points, evenly spread over the scan's order (the range grid's rows),
// with the triangles among them.
Scan thinned(Scan s, std::size_t target) {
  const std::size_t n = s.points.size();
  if (n <= target) return s;
  std::vector<char> keep(n, 0);
  for (std::size_t i = 0; i < n; ++i) keep[i] = (i + 1) * target / n > i * target / n;
  keep_points(s, keep);
  return s;
}

const std::string kSfm = MPUFACE_SHARED_DATA "/sfm3448";

bool have_sfm() {
  return std::filesystem::exists(kSfm + "/model.json");
}

// The kinect-preset frontal2 capture of subject 1 of `model`, thinned to 10,000 points.
Scan kinect_capture(const synth::FaceModel& model) {
  return thinned(synth::capture_scan(model, synth::make_preset("kinect"), 1, 1, "frontal2").scan,
                 kPoints);
}

// `alternatives`: ProbeSettings::max_alternatives (the default, or 0: the chosen frame only, the
// same-run baseline of the other frames' cost).
void time_prepare(benchmark::State& state, const Scan& raw, const std::string& name,
                  std::size_t alternatives) {
  ProbeSettings settings;
  settings.max_alternatives = alternatives;
  prepare_probe(raw, name, settings);  // warm-up: the embedded reference face, thread pools
  PreparedProbe p;
  for (auto _ : state) {
    p = prepare_probe(raw, name, settings);
    benchmark::DoNotOptimize(p.scan.points.data());
  }
  state.counters["points"] = static_cast<double>(raw.points.size());
  state.counters["probe_points"] = static_cast<double>(p.scan.points.size());
  state.counters["hk"] = p.landmarks.method == LandmarkMethod::kHk ? 1 : 0;
  state.counters["frames"] = static_cast<double>(p.frames().size());
  state.counters["threads"] = omp_get_max_threads();
}

// The built-in face, or the MPUFACE_PREP_SCAN file as read.
void BM_PrepareProbe(benchmark::State& state, std::size_t alternatives) {
  static const Scan scan = [] {
    if (const char* path = scan_path()) return read_scan(path);
    return kinect_capture(synth::subdivide(synth::builtin_face_model()));
  }();
  time_prepare(state, scan, scan_path() ? scan_path() : "builtin_kinect_frontal2", alternatives);
  state.counters["real_scan"] = scan_path() ? 1 : 0;
}

// The Surrey Face Model (built from real scans) through the same capture (registered only when
// the shared sfm3448 model is present and no MPUFACE_PREP_SCAN is given).
void BM_PrepareProbeSfm3448(benchmark::State& state) {
  static const Scan scan = kinect_capture(synth::subdivide(synth::load_fmm(kSfm)));
  time_prepare(state, scan, "sfm3448_kinect_frontal2", ProbeSettings{}.max_alternatives);
}

// Single runs, process CPU time beside the wall time (the CPU figure is steadier on a shared
// machine; on an idle one the wall time is at least CPU / threads).
void configure(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->MeasureProcessCPUTime()
      ->Iterations(1)
      ->Repetitions(9)
      ->ReportAggregatesOnly(true);
}

const bool kRegistered = [] {
  const std::size_t by_default = ProbeSettings{}.max_alternatives;
  configure(benchmark::RegisterBenchmark(
      "BM_PrepareProbe", [by_default](benchmark::State& s) { BM_PrepareProbe(s, by_default); }));
  configure(benchmark::RegisterBenchmark("BM_PrepareProbe/one_frame",
                                         [](benchmark::State& s) { BM_PrepareProbe(s, 0); }));
  if (have_sfm() && !scan_path()) {
    configure(benchmark::RegisterBenchmark("BM_PrepareProbeSfm3448", BM_PrepareProbeSfm3448));
  }
  return true;
}();

}  // namespace
