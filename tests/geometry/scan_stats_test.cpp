#include "geometry/scan_stats.hpp"

#include <gtest/gtest.h>

namespace mpuface {
namespace {

// An n x n grid of unit squares (two triangles each) at spacing h, optionally with one square
// cell removed to make a hole.
Scan grid(int n, float h, bool hole) {
  Scan s;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) s.points.emplace_back(i * h, j * h, 0.0f);
  }
  const auto id = [n](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (hole && i == n / 2 && j == n / 2) continue;
      s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return s;
}

TEST(ScanStats, GridCountsBoundaryAndSpacing) {
  const ScanStats s = compute_stats(grid(10, 2.0f, false));
  EXPECT_EQ(s.points, 121u);
  EXPECT_EQ(s.triangles, 200u);
  EXPECT_EQ(s.boundary_edges, 40u);
  EXPECT_EQ(s.boundary_loops, 1u);
  EXPECT_EQ(s.non_manifold_edges, 0u);
  EXPECT_FLOAT_EQ(s.bbox_max.x(), 20.0f);
  // 220 axis edges of 2 mm and 100 diagonals of 2*sqrt(2) mm.
  EXPECT_NEAR(s.spacing_mm, (220 * 2.0 + 100 * 2.0 * std::sqrt(2.0)) / 320.0, 1e-9);
}

TEST(ScanStats, HoleAddsALoop) {
  const ScanStats s = compute_stats(grid(10, 1.0f, true));
  EXPECT_EQ(s.boundary_edges, 44u);
  EXPECT_EQ(s.boundary_loops, 2u);
}

TEST(ScanStats, PointSetSpacingIsNearestNeighbour) {
  Scan s = grid(20, 1.5f, false);
  s.triangles.clear();
  EXPECT_NEAR(compute_stats(s).spacing_mm, 1.5, 1e-6);
}

TEST(ScanStats, EmptyAndSinglePoint) {
  Scan s;
  EXPECT_EQ(compute_stats(s).points, 0u);
  s.points.emplace_back(1, 2, 3);
  const ScanStats one = compute_stats(s);
  EXPECT_EQ(one.spacing_mm, 0.0);
  EXPECT_FLOAT_EQ(one.bbox_min.z(), 3.0f);
}

}  // namespace
}  // namespace mpuface
