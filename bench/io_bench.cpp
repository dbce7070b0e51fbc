// Scan I/O throughput: parse time of a face-sized grid scan in each readable format.
#include <benchmark/benchmark.h>

#include <cmath>

#include "mpuface/scan_io.hpp"

namespace {

using mpuface::Scan;
using mpuface::ScanFormat;

// A 0.8 mm range grid, as the virtual scanner (host/synth) makes it: side x side points.
Scan face_grid(int side) {
  Scan s;
  for (int j = 0; j < side; ++j) {
    for (int i = 0; i < side; ++i) {
      const float x = (i - side / 2) * 0.8f, y = (j - side / 2) * 0.8f;
      s.points.emplace_back(x, y, 60.0f * std::cos(x / 90.0f) * std::cos(y / 110.0f));
      s.normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  }
  for (int j = 0; j + 1 < side; ++j) {
    for (int i = 0; i + 1 < side; ++i) {
      const auto a = static_cast<std::uint32_t>(j * side + i);
      s.triangles.push_back({a, a + 1, a + 1 + static_cast<std::uint32_t>(side)});
      s.triangles.push_back(
          {a, a + 1 + static_cast<std::uint32_t>(side), a + static_cast<std::uint32_t>(side)});
    }
  }
  return s;
}

void BM_Parse(benchmark::State& state, ScanFormat format, bool binary) {
  const Scan scan = face_grid(static_cast<int>(state.range(0)));
  const std::string bytes = mpuface::format_scan(scan, format, {.binary = binary});
  for (auto _ : state) {
    Scan parsed = mpuface::parse_scan(bytes, format, "bench");
    benchmark::DoNotOptimize(parsed.points.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes.size()));
  state.counters["points"] = static_cast<double>(scan.points.size());
}

BENCHMARK_CAPTURE(BM_Parse, ply_binary, ScanFormat::kPly, true)
    ->Arg(250)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Parse, ply_ascii, ScanFormat::kPly, false)
    ->Arg(250)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Parse, vrml, ScanFormat::kVrml, true)
    ->Arg(250)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
