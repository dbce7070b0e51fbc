// Spike and statistical outlier removal on synthetic surfaces with fixed seeds.
#include "geometry/preprocess.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "geometry_test_shapes.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::color_id;
using testing::id_color;
using testing::plane_grid;

// +-15 mm spikes on plane_grid(100, 1 mm) sites. Isolated: no two within 16 mm of each other
// (so the nearest neighbours of a spike are surface points), except two adjacent pairs.
std::set<std::size_t> inject_spikes(Scan& s, bool isolated, unsigned seed) {
  std::mt19937 rng(seed);
  std::set<std::size_t> spikes;
  if (isolated) spikes = {5050, 5051, 2020, 2021};  // +15 next to +15, -15 next to +15
  const auto far_from_all = [&](std::size_t c) {
    return std::all_of(spikes.begin(), spikes.end(), [&](std::size_t i) {
      return (s.points[i] - s.points[c]).head<2>().norm() >= 16.0f;
    });
  };
  for (int attempt = 0; attempt < 5000 && spikes.size() < 150; ++attempt) {
    const std::size_t c = rng() % s.points.size();
    if (!isolated || far_from_all(c)) spikes.insert(c);
  }
  for (const std::size_t i : spikes) s.points[i].z() += (i % 2 || i == 5050) ? 15.0f : -15.0f;
  return spikes;
}

// No spike survives, fewer than 1% of the other points go, and the triangles left are exactly
// those whose three points survive.
void expect_only_spikes_gone(const Scan& before, const Scan& after,
                             const std::set<std::size_t>& spikes) {
  std::vector<char> kept(before.points.size(), 0);
  for (const Rgb& c : after.colors) kept[color_id(c)] = 1;
  std::size_t good_removed = 0;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (spikes.count(i)) {
      EXPECT_FALSE(kept[i]) << "spike " << i << " survived";
    }
    good_removed += !kept[i] && !spikes.count(i);
  }
  EXPECT_LT(good_removed, (before.points.size() - spikes.size()) / 100);
  ASSERT_EQ(after.normals.size(), after.points.size());
  const auto alive = [&](const Triangle& t) { return kept[t[0]] && kept[t[1]] && kept[t[2]]; };
  EXPECT_EQ(after.triangles.size(), static_cast<std::size_t>(std::count_if(
                                        before.triangles.begin(), before.triangles.end(), alive)));
  for (const Triangle& t : after.triangles) {
    for (const std::uint32_t v : t) ASSERT_LT(v, after.points.size());
  }
}

TEST(Spikes, IsolatedSpikesGoGoodPointsStay) {
  Scan s = plane_grid(100, 1.0f, 0.05f, 3);
  s.normals.assign(s.points.size(), Eigen::Vector3f::UnitZ());
  const std::set<std::size_t> spikes = inject_spikes(s, true, 4);
  ASSERT_GE(spikes.size(), 20u);
  const Scan before = s;
  const std::size_t removed = remove_spikes(s);
  EXPECT_EQ(s.points.size(), before.points.size() - removed);
  expect_only_spikes_gone(before, s, spikes);
}

// Dense spikes see each other as their neighbours (a sparse layer 15 mm off the surface):
// remove_spikes alone is not meant for them, the outlier filter after it catches the rest.
TEST(Spikes, DenseSpikesGoWithTheOutlierFilterAfter) {
  Scan s = plane_grid(100, 1.0f, 0.05f, 5);
  s.normals.assign(s.points.size(), Eigen::Vector3f::UnitZ());
  const std::set<std::size_t> spikes = inject_spikes(s, false, 6);
  ASSERT_EQ(spikes.size(), 150u);
  const Scan before = s;
  remove_spikes(s);
  remove_statistical_outliers(s);
  expect_only_spikes_gone(before, s, spikes);
}

TEST(Spikes, CurvedFaceLikeSurfaceKeepsEveryPoint) {
  Scan s;
  for (int j = -100; j < 100; ++j) {
    for (int i = -80; i < 80; ++i) {
      const float x = i * 0.8f, y = j * 0.8f;
      s.points.emplace_back(x, y, 60.0f * std::cos(x / 60.0f) * std::cos(y / 80.0f));
    }
  }
  EXPECT_EQ(remove_spikes(s), 0u);
}

TEST(Spikes, EmptyAndTinyScans) {
  Scan s;
  EXPECT_EQ(remove_spikes(s), 0u);
  s.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 50}};
  EXPECT_EQ(remove_spikes(s), 0u);
  EXPECT_EQ(s.points.size(), 3u);
  testing::expect_error([&] { remove_spikes(s, {.max_offset_mm = 0}); }, ErrorKind::kUsage,
                        "max offset");
}

TEST(Outliers, FarPointsGo) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 60.0f), far(150.0f, 300.0f);
  Scan s;
  for (int i = 0; i < 3600; ++i) s.points.emplace_back(u(rng), u(rng), 0.02f * u(rng));
  for (int i = 0; i < 30; ++i) s.points.emplace_back(far(rng), u(rng), far(rng) - 200.0f);
  for (std::size_t i = 0; i < s.points.size(); ++i) s.colors.push_back(id_color(i));
  const std::size_t removed = remove_statistical_outliers(s);
  for (const Rgb& c : s.colors) EXPECT_LT(color_id(c), 3600u) << "an outlier survived";
  EXPECT_GE(removed, 30u);
  EXPECT_LT(removed, 30u + 36u);
}

TEST(Outliers, EmptySingleAndBadSettings) {
  Scan s;
  EXPECT_EQ(remove_statistical_outliers(s), 0u);
  s.points = {{1, 2, 3}};
  EXPECT_EQ(remove_statistical_outliers(s), 0u);
  s.points.emplace_back(1, 2, 4);  // two points, equally far from each other: both stay
  EXPECT_EQ(remove_statistical_outliers(s), 0u);
  testing::expect_error([&] { remove_statistical_outliers(s, {.k = 0}); }, ErrorKind::kUsage,
                        "k >= 1");
}

}  // namespace
}  // namespace mpuface
