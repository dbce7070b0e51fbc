// Landmark detection cost on a gavabdb-preset frontal capture (sfm3448 when present, else the
// built-in face): what a probe pays (coarse MPU fit + detection), what enrollment adds on top of
// its full fit (detection only), and the coarse fit alone.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "enroll/enroll.hpp"
#include "face/landmarks.hpp"
#include "synth/capture.hpp"

namespace {

using namespace mpuface;

bool have_sfm() {
  return std::filesystem::exists(std::string(MPUFACE_SHARED_DATA "/sfm3448") + "/model.json");
}

// The cleaned scan, as enrollment and probes see it.
const Scan& clean_face() {
  static const Scan scan = [] {
    const synth::FaceModel model = synth::subdivide(
        have_sfm() ? synth::load_fmm(MPUFACE_SHARED_DATA "/sfm3448") : synth::builtin_face_model());
    const Scan raw =
        synth::capture_scan(model, synth::make_preset("gavabdb"), 1, 1, "frontal1").scan;
    return clean_scan(raw, "cara1_frontal1", {});
  }();
  return scan;
}

void report(benchmark::State& state, const LandmarkResult& r) {
  state.counters["points"] = static_cast<double>(clean_face().points.size());
  state.counters["hk"] = r.method == LandmarkMethod::kHk ? 1 : 0;
  state.counters["confidence"] = r.confidence;
  state.counters["sfm3448"] = have_sfm() ? 1 : 0;
}

void BM_LocateLandmarks(benchmark::State& state) {
  const Scan& face = clean_face();
  LandmarkResult r;
  for (auto _ : state) r = locate_landmarks(face, face_mpu_settings());
  report(state, r);
}
BENCHMARK(BM_LocateLandmarks)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DetectLandmarksOnFullFit(benchmark::State& state) {
  const Scan& face = clean_face();
  const MpuImplicit full = MpuImplicit::fit(face.points, face.normals, face_mpu_settings());
  LandmarkResult r;
  for (auto _ : state) r = detect_landmarks(full, face);
  report(state, r);
  state.counters["cells"] = static_cast<double>(full.stats().cells);
}
BENCHMARK(BM_DetectLandmarksOnFullFit)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CoarseFit(benchmark::State& state) {
  const Scan& face = clean_face();
  MpuSettings coarse = face_mpu_settings();
  coarse.max_level = LandmarkSettings{}.fine_level;
  MpuStats stats;
  for (auto _ : state) stats = MpuImplicit::fit(face.points, face.normals, coarse).stats();
  state.counters["points"] = static_cast<double>(face.points.size());
  state.counters["cells"] = static_cast<double>(stats.cells);
  state.counters["depth"] = stats.depth;
}
BENCHMARK(BM_CoarseFit)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
