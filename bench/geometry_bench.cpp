// Scan preprocessing on a face-sized point set (~30k points at 0.8 mm): kd-tree build and
// queries, PCA normals, spike and statistical outlier removal, voxel resampling.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "geometry/kdtree.hpp"
#include "geometry/preprocess.hpp"

namespace {

using mpuface::Scan;

// A side x side range grid over a smooth face-like bump, with 0.05 mm noise.
Scan face_points(int side) {
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  Scan s;
  for (int j = 0; j < side; ++j) {
    for (int i = 0; i < side; ++i) {
      const float x = (i - side / 2) * 0.8f, y = (j - side / 2) * 0.8f;
      s.points.emplace_back(x, y, 60.0f * std::cos(x / 90.0f) * std::cos(y / 110.0f) + noise(rng));
    }
  }
  return s;
}

constexpr int kSide = 173;  // 29929 points

void BM_KdTreeBuild(benchmark::State& state) {
  const Scan scan = face_points(kSide);
  for (auto _ : state) {
    mpuface::KdTree tree(scan.points, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(tree.size());
  }
  state.counters["points"] = static_cast<double>(scan.points.size());
}
BENCHMARK(BM_KdTreeBuild)->Arg(16)->Unit(benchmark::kMillisecond);

// Queries near, not on, the surface, as ICP issues them. One iteration = one query. The
// argument: the tree's leaf size.
void BM_KdTreeNearest(benchmark::State& state) {
  const Scan scan = face_points(kSide);
  const mpuface::KdTree tree(scan.points, static_cast<int>(state.range(0)));
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> jitter(-1.0f, 1.0f);
  std::vector<Eigen::Vector3f> queries(4096);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    queries[i] = scan.points[(i * 7919) % scan.points.size()] +
                 Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng));
  }
  std::size_t q = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tree.nearest(queries[q]));
    q = (q + 1) % queries.size();
  }
}
BENCHMARK(BM_KdTreeNearest)->Arg(4)->Arg(8)->Arg(16)->Unit(benchmark::kNanosecond);

// The argument: k (the leaf size: the second, 16 by default).
void BM_KdTreeKnn(benchmark::State& state) {
  const Scan scan = face_points(kSide);
  const mpuface::KdTree tree(scan.points, static_cast<int>(state.range(1)));
  std::vector<std::uint32_t> idx;
  std::vector<float> d2;
  std::size_t q = 0;
  for (auto _ : state) {
    tree.knn(scan.points[q], static_cast<int>(state.range(0)), idx, d2);
    benchmark::DoNotOptimize(idx.data());
    q = (q + 7919) % scan.points.size();
  }
}
BENCHMARK(BM_KdTreeKnn)
    ->Args({9, 8})
    ->Args({9, 16})
    ->Args({16, 8})
    ->Args({16, 16})
    ->Unit(benchmark::kNanosecond);

void BM_EstimateNormals(benchmark::State& state) {
  Scan scan = face_points(kSide);
  const mpuface::NormalSettings settings{.make_consistent = state.range(0) != 0};
  for (auto _ : state) {
    mpuface::estimate_normals(scan, settings);
    benchmark::DoNotOptimize(scan.normals.data());
  }
  state.counters["points"] = static_cast<double>(scan.points.size());
}
BENCHMARK(BM_EstimateNormals)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RemoveSpikes(benchmark::State& state) {
  const Scan scan = face_points(kSide);
  for (auto _ : state) {
    Scan copy = scan;
    benchmark::DoNotOptimize(mpuface::remove_spikes(copy));
  }
}
BENCHMARK(BM_RemoveSpikes)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RemoveOutliers(benchmark::State& state) {
  const Scan scan = face_points(kSide);
  for (auto _ : state) {
    Scan copy = scan;
    benchmark::DoNotOptimize(mpuface::remove_statistical_outliers(copy));
  }
}
BENCHMARK(BM_RemoveOutliers)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ResampleUniform(benchmark::State& state) {
  const Scan scan = face_points(kSide);
  for (auto _ : state) {
    const Scan out = mpuface::resample_uniform(scan, 2.0f);
    benchmark::DoNotOptimize(out.points.data());
  }
}
BENCHMARK(BM_ResampleUniform)->Unit(benchmark::kMillisecond);

}  // namespace
