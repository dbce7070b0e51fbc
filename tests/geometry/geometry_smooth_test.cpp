// smooth_to_local_planes (host/geometry/smooth.cpp): MLS plane projection against oracles that
// do not share its code: the true plane of a noisy grid, the true sphere under a noise-free
// Fibonacci sampling (with the plane fit's known inward bias predicted from the true normals),
// and the documented usage errors and no-op cases.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "geometry/preprocess.hpp"
#include "geometry_test_shapes.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::plane_grid;
using testing::sphere;

// RMS of z over the points: the distance to the true plane z = 0.
double smooth_rms_z(const Scan& s) {
  double sum = 0;
  for (const Eigen::Vector3f& p : s.points) sum += double(p.z()) * p.z();
  return std::sqrt(sum / static_cast<double>(s.points.size()));
}

TEST(GeometrySmooth, NoisyPlaneResidualDropsMoreThanTwofold) {
  Scan s = plane_grid(60, 1.0f, 0.3f, 7);
  const double before = smooth_rms_z(s);
  ASSERT_NEAR(before, 0.3, 0.02);  // the noise is what it says
  const std::vector<Eigen::Vector3f> raw = s.points;
  smooth_to_local_planes(s);
  ASSERT_EQ(s.points.size(), raw.size());
  const double after = smooth_rms_z(s);
  std::printf("[ smooth   ] noisy plane: RMS %.3f -> %.3f mm\n", before, after);
  EXPECT_LT(after, before / 2.0);
  // A plane projection moves points along the local plane's normal, which the noise tilts by
  // a few degrees: x and y move by a small fraction of the 1 mm pitch.
  double lateral = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    lateral = std::max(lateral, double((s.points[i] - raw[i]).head<2>().norm()));
  }
  EXPECT_LT(lateral, 0.25);
  // A second pass smooths further, never rougher.
  Scan twice = plane_grid(60, 1.0f, 0.3f, 7);
  smooth_to_local_planes(twice, {.k = 24, .passes = 2});
  EXPECT_LT(smooth_rms_z(twice), after);
}

TEST(GeometrySmooth, ExactPlaneDoesNotMove) {
  Scan s = plane_grid(30, 1.5f, 0.0f, 1);
  const std::vector<Eigen::Vector3f> raw = s.points;
  smooth_to_local_planes(s);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    ASSERT_LT((s.points[i] - raw[i]).norm(), 1e-4f) << "point " << i;
  }
}

// The plane through the Gaussian-weighted centroid of a sphere's k neighbours lies inside the
// sphere: a point moves inwards by the weighted mean depth of its neighbours below its tangent
// plane, sum w_j (p_i - p_j).n_i / sum w_j with the true normal n_i, about 0.42 a^2 / (2R) for
// a neighbourhood of radius a (~0.13 mm for k = 24 at 2 mm on R = 50). Computed here by brute
// force on every 25th point, and compared with what the projection did.
TEST(GeometrySmooth, NoiseFreeSphereMovesOnlyByThePlaneFitsInwardBias) {
  constexpr float kR = 50.0f;
  const Eigen::Vector3f centre(10.0f, -20.0f, 300.0f);
  Scan s = sphere(kR, 2.0f, centre);
  ASSERT_GT(s.points.size(), 7000u);
  const std::vector<Eigen::Vector3f> raw = s.points;
  const SmoothSettings settings;  // k = 24, one pass
  smooth_to_local_planes(s, settings);

  double max_move = 0, max_off_sphere = 0, worst_vs_oracle = 0, max_tangential = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const Eigen::Vector3f n = (raw[i] - centre).normalized();
    const Eigen::Vector3f d = s.points[i] - raw[i];
    max_move = std::max(max_move, double(d.norm()));
    max_off_sphere = std::max(max_off_sphere, double(std::abs((s.points[i] - centre).norm() - kR)));
    max_tangential = std::max(max_tangential, double((d - d.dot(n) * n).norm()));
    if (i % 25 != 0) continue;
    std::vector<std::pair<float, std::size_t>> by_distance(raw.size());
    for (std::size_t j = 0; j < raw.size(); ++j)
      by_distance[j] = {(raw[j] - raw[i]).squaredNorm(), j};
    std::partial_sort(by_distance.begin(), by_distance.begin() + settings.k, by_distance.end());
    const double h2 = by_distance[static_cast<std::size_t>(settings.k - 1)].first;
    double wsum = 0, depth = 0;
    for (int j = 0; j < settings.k; ++j) {
      const auto [d2, index] = by_distance[static_cast<std::size_t>(j)];
      const double w = std::exp(-d2 / h2);
      wsum += w;
      depth += w * double((raw[i] - raw[index]).dot(n));
    }
    const double predicted = depth / wsum;  // inwards (> 0)
    const double moved_in = -double(d.dot(n));
    worst_vs_oracle = std::max(worst_vs_oracle, std::abs(moved_in - predicted));
  }
  std::printf(
      "[ smooth   ] sphere R 50 at 2 mm, k 24: max move %.3f mm, max |r - R| %.3f mm, max "
      "tangential %.4f mm, worst |move - predicted bias| %.4f mm\n",
      max_move, max_off_sphere, max_tangential, worst_vs_oracle);
  EXPECT_LT(max_move, 0.2);          // barely moves: well below the 2 mm spacing ...
  EXPECT_LT(max_tangential, 0.01);   // ... and only along the normal
  EXPECT_LT(worst_vs_oracle, 0.02);  // ... by the plane fit's inward bias, nothing else
}

// With a neighbourhood of 8 the bias is a fraction of it (0.42 a^2 / 2R, a ~3.2 mm: 0.04 mm).
TEST(GeometrySmooth, NoiseFreeSphereWithSmallNeighbourhoodBarelyMoves) {
  const Eigen::Vector3f centre(0.0f, 0.0f, 0.0f);
  Scan s = sphere(50.0f, 2.0f, centre);
  const std::vector<Eigen::Vector3f> raw = s.points;
  smooth_to_local_planes(s, {.k = 8, .passes = 1});
  double max_move = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    max_move = std::max(max_move, double((s.points[i] - raw[i]).norm()));
  }
  EXPECT_LT(max_move, 0.1);
}

TEST(GeometrySmooth, BadSettingsAreUsageErrors) {
  Scan s = plane_grid(10, 1.0f, 0.1f, 3);
  for (int k : {-1, 0, 1, 2}) {
    SCOPED_TRACE(k);
    testing::expect_error([&] { smooth_to_local_planes(s, {.k = k, .passes = 1}); },
                          ErrorKind::kUsage, "k >= 3");
  }
  testing::expect_error([&] { smooth_to_local_planes(s, {.k = 8, .passes = -1}); },
                        ErrorKind::kUsage, "passes >= 0");
  Scan empty;  // the settings are checked before the size
  testing::expect_error([&] { smooth_to_local_planes(empty, {.k = 2, .passes = 1}); },
                        ErrorKind::kUsage, "k >= 3");
}

TEST(GeometrySmooth, FewerPointsThanKOrNoPassesLeaveTheScanAlone) {
  const Scan original = plane_grid(4, 1.0f, 0.5f, 11);  // 16 points, noisy
  Scan s = original;
  smooth_to_local_planes(s, {.k = 17, .passes = 1});
  EXPECT_TRUE(s.points == original.points);
  smooth_to_local_planes(s, {.k = 8, .passes = 0});
  EXPECT_TRUE(s.points == original.points);
  Scan empty;
  smooth_to_local_planes(empty);
  EXPECT_TRUE(empty.points.empty());
  // Exactly k points are smoothed.
  smooth_to_local_planes(s, {.k = 16, .passes = 1});
  EXPECT_FALSE(s.points == original.points);
}

TEST(GeometrySmooth, KeepsNormalsTrianglesColoursAndIsThreadCountIndependent) {
  Scan base = plane_grid(40, 1.0f, 0.3f, 5);
  base.normals.assign(base.points.size(), Eigen::Vector3f(0.0f, 0.6f, 0.8f));
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  Scan one = base;
  smooth_to_local_planes(one);
  omp_set_num_threads(2);
  Scan two = base;
  smooth_to_local_planes(two);
  omp_set_num_threads(threads);
  EXPECT_TRUE(one.points == two.points);  // bit for bit
  EXPECT_TRUE(one.normals == base.normals);
  EXPECT_TRUE(one.triangles == base.triangles);
  EXPECT_TRUE(one.colors == base.colors);
}

}  // namespace
}  // namespace mpuface
