// Scan preprocessing: PCA normals and their orientation, point compaction and voxel
// resampling, on synthetic surfaces with fixed seeds.
#include "geometry/preprocess.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include "geometry/kdtree.hpp"
#include "geometry_test_shapes.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::color_id;
using testing::degrees;
using testing::id_color;
using testing::kPiF;
using testing::plane_grid;
using testing::sphere;

TEST(Normals, PlaneIsExactlyPlusZ) {
  Scan s = plane_grid(30, 1.0f, 0.0f, 1);
  estimate_normals(s);
  ASSERT_EQ(s.normals.size(), s.points.size());
  for (const Eigen::Vector3f& n : s.normals)
    EXPECT_NEAR((n - Eigen::Vector3f::UnitZ()).norm(), 0, 1e-5);
  // Facing away from `towards`: every normal flips to -z.
  estimate_normals(s, {.k = 8, .towards = {0.2f, 0.0f, -1.0f}});
  for (const Eigen::Vector3f& n : s.normals)
    EXPECT_NEAR((n + Eigen::Vector3f::UnitZ()).norm(), 0, 1e-5);
}

TEST(Normals, SphereIsRadialAndOutwardAfterPropagation) {
  const Eigen::Vector3f centre(5, -3, 100);
  Scan s = sphere(20.0f, 1.0f, centre);
  ASSERT_GT(s.points.size(), 4000u);
  estimate_normals(s, {.k = 16, .make_consistent = false});
  std::size_t inward = 0, below = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    inward += s.normals[i].dot(s.points[i] - centre) < 0;
    below += s.points[i].z() < centre.z();
  }
  // Oriented towards +z alone, the lower half points inwards (up to a few at the equator).
  EXPECT_NEAR(static_cast<double>(inward), static_cast<double>(below), 0.01 * s.points.size());

  estimate_normals(s, {.k = 16});
  float worst = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    EXPECT_NEAR(s.normals[i].norm(), 1.0f, 1e-5f);
    worst = std::max(worst, degrees(s.normals[i], s.points[i] - centre));
  }
  EXPECT_LT(worst, 2.0f);  // radial and outward everywhere, far side included
}

TEST(Normals, SteepProfileStaysConsistent) {
  // A cylinder about the y axis swept from -130 to +130 degrees off +z: its sides turn away.
  Scan s;
  for (int a = -130; a <= 130; ++a) {
    for (int y = 0; y < 20; ++y) {
      const float t = static_cast<float>(a) * kPiF / 180.0f;
      s.points.emplace_back(30.0f * std::sin(t), static_cast<float>(y), 30.0f * std::cos(t));
    }
  }
  estimate_normals(s);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const Eigen::Vector3f radial(s.points[i].x(), 0.0f, s.points[i].z());
    ASSERT_LT(degrees(s.normals[i], radial), 3.0f) << "point " << i;
  }
}

TEST(Normals, NoisyPlaneWithinAFewDegrees) {
  Scan s = plane_grid(40, 1.0f, 0.1f, 2);
  estimate_normals(s);
  std::vector<float> err;
  for (const Eigen::Vector3f& n : s.normals) err.push_back(degrees(n, Eigen::Vector3f::UnitZ()));
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 2.0f);
  EXPECT_LT(err[err.size() * 95 / 100], 4.0f);
  EXPECT_LT(err.back(), 8.0f);
}

TEST(Normals, TooFewPointsOrBadSettingsAreUsageErrors) {
  Scan s;
  testing::expect_error([&] { estimate_normals(s); }, ErrorKind::kUsage, "at least 3 points");
  s.points = {{0, 0, 0}, {1, 0, 0}};
  testing::expect_error([&] { estimate_normals(s); }, ErrorKind::kUsage, "at least 3 points");
  s.points.emplace_back(0, 1, 0);
  testing::expect_error([&] { estimate_normals(s, {.k = 2}); }, ErrorKind::kUsage, "k >= 3");
  testing::expect_error(
      [&] {
        estimate_normals(s, {.towards = {0, 0, 0}});
      },
      ErrorKind::kUsage, "non-zero");
  estimate_normals(s);  // exactly 3 points: their plane
  for (const Eigen::Vector3f& n : s.normals) EXPECT_NEAR(n.z(), 1.0f, 1e-6f);
}

TEST(KeepPoints, RemapsTrianglesNormalsAndColours) {
  Scan s = plane_grid(6, 1.0f, 0.0f, 6);
  s.normals.resize(s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i) s.normals[i] = s.points[i].normalized();
  const Scan before = s;
  std::vector<char> keep(s.points.size(), 1);
  for (const std::size_t i : {0u, 7u, 14u, 35u}) keep[i] = 0;
  std::size_t expect_tris = 0;
  for (const Triangle& t : before.triangles) expect_tris += keep[t[0]] && keep[t[1]] && keep[t[2]];

  EXPECT_EQ(keep_points(s, keep), 4u);
  ASSERT_EQ(s.points.size(), 32u);
  ASSERT_EQ(s.normals.size(), 32u);
  ASSERT_EQ(s.colors.size(), 32u);
  ASSERT_EQ(s.triangles.size(), expect_tris);
  std::set<std::array<std::size_t, 3>> expect, got;
  for (const Triangle& t : before.triangles) {
    if (keep[t[0]] && keep[t[1]] && keep[t[2]]) expect.insert({t[0], t[1], t[2]});
  }
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const std::size_t old = color_id(s.colors[i]);
    EXPECT_TRUE(keep[old]);
    EXPECT_EQ(s.points[i], before.points[old]);
    EXPECT_EQ(s.normals[i], before.normals[old]);
  }
  for (const Triangle& t : s.triangles) {
    for (const std::uint32_t v : t) ASSERT_LT(v, s.points.size());
    got.insert({color_id(s.colors[t[0]]), color_id(s.colors[t[1]]), color_id(s.colors[t[2]])});
  }
  EXPECT_EQ(got, expect);  // the same triangles, same winding, in new indices

  testing::expect_error([&] { keep_points(s, keep); }, ErrorKind::kUsage, "flags for");
  Scan empty;
  EXPECT_EQ(keep_points(empty, {}), 0u);
}

TEST(Resample, OneRealPointPerCellAtTheSpacing) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(0.0f, 40.0f), v(-1.0f, 1.0f);
  Scan s;
  for (int i = 0; i < 20000; ++i) {
    s.points.emplace_back(u(rng), u(rng), 0.5f * std::sin(s.points.size() * 0.01f));
    s.normals.push_back(Eigen::Vector3f(v(rng), v(rng), 1.0f).normalized());
    s.colors.push_back(id_color(s.colors.size()));
  }
  s.triangles.push_back({0, 1, 2});
  const float h = 2.0f;
  const Scan r = resample_uniform(s, h);
  EXPECT_TRUE(r.triangles.empty());
  ASSERT_EQ(r.normals.size(), r.points.size());
  ASSERT_EQ(r.colors.size(), r.points.size());
  Eigen::Vector3f lo = s.points[0];
  for (const auto& p : s.points) lo = lo.cwiseMin(p);
  const auto cell = [&](const Eigen::Vector3f& p) {
    const Eigen::Vector3f c = ((p - lo) / h).array().floor();
    return std::array<int, 3>{int(c.x()), int(c.y()), int(c.z())};
  };
  std::set<std::array<int, 3>> occupied, chosen;
  for (const auto& p : s.points) occupied.insert(cell(p));
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const std::size_t src = color_id(r.colors[i]);
    EXPECT_EQ(r.points[i], s.points[src]);
    EXPECT_EQ(r.normals[i], s.normals[src]);
    EXPECT_TRUE(chosen.insert(cell(r.points[i])).second) << "two points in one cell";
  }
  EXPECT_EQ(chosen, occupied);
  EXPECT_TRUE(std::is_sorted(r.points.begin(), r.points.end(),
                             [&](const auto& a, const auto& b) { return cell(a) < cell(b); }));
  const KdTree tree(r.points);
  std::vector<std::uint32_t> idx;
  std::vector<float> d2;
  double sum = 0, lowest = 1e9;
  for (const auto& p : r.points) {
    tree.knn(p, 2, idx, d2);
    sum += std::sqrt(d2[1]);
    lowest = std::min<double>(lowest, std::sqrt(d2[1]));
  }
  EXPECT_NEAR(sum / static_cast<double>(r.points.size()), h, 0.2 * h);
  EXPECT_GT(lowest, 0.4 * h);

  Scan shuffled = s;  // the same cells and representatives whatever the input order
  std::vector<std::size_t> perm(s.points.size());
  std::iota(perm.begin(), perm.end(), 0u);
  std::shuffle(perm.begin(), perm.end(), rng);
  for (std::size_t i = 0; i < perm.size(); ++i) shuffled.points[i] = s.points[perm[i]];
  shuffled.normals.clear();
  shuffled.colors.clear();
  shuffled.triangles.clear();
  const Scan r2 = resample_uniform(shuffled, h);
  EXPECT_EQ(r2.points, r.points);
  EXPECT_TRUE(r2.normals.empty() && r2.colors.empty());
}

TEST(Resample, EmptyAndBadSpacing) {
  EXPECT_TRUE(resample_uniform(Scan{}, 1.0f).empty());
  const Scan s = sphere(5.0f, 1.0f);
  testing::expect_error([&] { resample_uniform(s, 0.0f); }, ErrorKind::kUsage, "spacing");
  testing::expect_error([&] { resample_uniform(s, std::numeric_limits<float>::quiet_NaN()); },
                        ErrorKind::kUsage, "spacing");
  EXPECT_EQ(resample_uniform(s, 100.0f).points.size(), 1u);
}

}  // namespace
}  // namespace mpuface
