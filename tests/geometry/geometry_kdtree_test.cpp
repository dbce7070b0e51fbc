// KdTree against brute force: random clouds of many sizes, k beyond n, duplicates and
// degenerate (collinear, coplanar) sets, and concurrent queries.
#include "geometry/kdtree.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <thread>
#include <vector>

#include "test_util.hpp"

namespace mpuface {
namespace {

using Cloud = std::vector<Eigen::Vector3f>;

Cloud random_cloud(std::size_t n, unsigned seed, float extent = 100.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent);
  Cloud pts(n);
  for (auto& p : pts) p = Eigen::Vector3f(u(rng), u(rng), u(rng));
  return pts;
}

// Squared distance computed the way nanoflann does (x, y, z in order, float).
float dist2(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  float s = 0;
  for (int d = 0; d < 3; ++d) s += (a[d] - b[d]) * (a[d] - b[d]);
  return s;
}

std::vector<float> brute_knn(const Cloud& pts, const Eigen::Vector3f& q, int k) {
  std::vector<float> d(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) d[i] = dist2(pts[i], q);
  std::sort(d.begin(), d.end());
  d.resize(std::min<std::size_t>(d.size(), static_cast<std::size_t>(std::max(k, 0))));
  return d;
}

// knn, nearest and radius agree with brute force at `queries` query points (some of them the
// cloud's own points, the rest random).
void check_against_brute_force(const Cloud& pts, int k, int queries, unsigned seed) {
  const KdTree tree(pts);
  ASSERT_EQ(tree.size(), pts.size());
  Cloud qs = random_cloud(static_cast<std::size_t>(queries), seed + 1, 110.0f);
  for (std::size_t i = 0; i < pts.size() && i < qs.size(); i += 2) qs[i] = pts[i];
  std::vector<std::uint32_t> idx;
  std::vector<float> d2;
  for (const Eigen::Vector3f& q : qs) {
    tree.knn(q, k, idx, d2);
    const std::vector<float> expect = brute_knn(pts, q, k);
    ASSERT_EQ(idx.size(), expect.size());
    ASSERT_EQ(d2.size(), expect.size());
    for (std::size_t e = 0; e < idx.size(); ++e) {
      ASSERT_LT(idx[e], pts.size());
      EXPECT_FLOAT_EQ(d2[e], dist2(pts[idx[e]], q));  // the distance belongs to the index
      EXPECT_FLOAT_EQ(d2[e], expect[e]) << "rank " << e << " of " << k;  // nearest first
    }
    EXPECT_EQ(std::set<std::uint32_t>(idx.begin(), idx.end()).size(), idx.size());

    float nd2 = -1;
    const std::int64_t nn = tree.nearest(q, &nd2);
    if (pts.empty()) {
      EXPECT_EQ(nn, -1);
      continue;
    }
    ASSERT_GE(nn, 0);
    EXPECT_FLOAT_EQ(nd2, brute_knn(pts, q, 1)[0]);
    EXPECT_FLOAT_EQ(nd2, dist2(pts[static_cast<std::size_t>(nn)], q));

    // A radius that catches a few points; those within 1e-4 of the boundary may go either way.
    const float r = std::sqrt(expect.back()) * 1.01f + 0.5f;
    tree.radius(q, r, idx);
    std::vector<char> found(pts.size(), 0);
    for (const std::uint32_t i : idx) {
      ASSERT_LT(i, pts.size());
      EXPECT_EQ(found[i], 0) << "index reported twice";
      found[i] = 1;
    }
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const float d = std::sqrt(dist2(pts[i], q));
      if (std::abs(d - r) < 1e-4f * r) continue;
      EXPECT_EQ(found[i] != 0, d < r) << "point " << i << " at " << d << " for radius " << r;
    }
  }
}

TEST(KdTree, MatchesBruteForceAcrossSizes) {
  for (const std::size_t n : {0u, 1u, 2u, 10u, 1000u, 20000u}) {
    SCOPED_TRACE(n);
    const Cloud pts = random_cloud(n, 1234u + static_cast<unsigned>(n));
    for (const int k : {1, 3, 16}) check_against_brute_force(pts, k, n > 1000 ? 200 : 100, 7);
  }
}

TEST(KdTree, KLargerThanPointCountIsClipped) {
  const Cloud pts = random_cloud(5, 99);
  const KdTree tree(pts);
  std::vector<std::uint32_t> idx;
  std::vector<float> d2;
  tree.knn(Eigen::Vector3f::Zero(), 50, idx, d2);
  EXPECT_EQ(idx.size(), 5u);
  EXPECT_TRUE(std::is_sorted(d2.begin(), d2.end()));
  tree.knn(Eigen::Vector3f::Zero(), 0, idx, d2);
  EXPECT_TRUE(idx.empty());
  tree.knn(Eigen::Vector3f::Zero(), -3, idx, d2);
  EXPECT_TRUE(d2.empty());
  check_against_brute_force(pts, 50, 20, 3);
}

TEST(KdTree, EmptyAndSinglePoint) {
  const Cloud none;
  const KdTree empty(none);
  std::vector<std::uint32_t> idx{1, 2};
  std::vector<float> d2{1.0f};
  empty.knn(Eigen::Vector3f::Zero(), 4, idx, d2);
  EXPECT_TRUE(idx.empty() && d2.empty());
  EXPECT_EQ(empty.nearest(Eigen::Vector3f::Zero()), -1);
  empty.radius(Eigen::Vector3f::Zero(), 1e9f, idx);
  EXPECT_TRUE(idx.empty());

  const Cloud one{{1, 2, 3}};
  const KdTree tree(one);
  float d = 0;
  EXPECT_EQ(tree.nearest(Eigen::Vector3f(1, 2, 5), &d), 0);
  EXPECT_FLOAT_EQ(d, 4.0f);
  tree.radius(Eigen::Vector3f(1, 2, 5), 2.0f, idx);  // inclusive: the point is exactly at 2
  EXPECT_EQ(idx, std::vector<std::uint32_t>{0});
  tree.radius(Eigen::Vector3f(1, 2, 5), 1.99f, idx);
  EXPECT_TRUE(idx.empty());
  tree.radius(Eigen::Vector3f(1, 2, 3), -1.0f, idx);
  EXPECT_TRUE(idx.empty());
}

TEST(KdTree, DuplicatePoints) {
  Cloud pts = random_cloud(300, 5);
  pts.reserve(640);
  for (int i = 0; i < 40; ++i) pts.push_back(pts[7]);  // 41 copies of one point
  for (int i = 0; i < 300; ++i) pts.push_back(pts[static_cast<std::size_t>(i)]);
  check_against_brute_force(pts, 16, 100, 11);
  check_against_brute_force(pts, 60, 20, 12);
  const KdTree tree(pts);
  std::vector<std::uint32_t> idx;
  tree.radius(pts[7], 0.0f, idx);  // radius 0 still finds the exact copies
  EXPECT_EQ(idx.size(), 42u);
}

TEST(KdTree, DegenerateLineAndPlane) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f);
  Cloud line(2000), plane(3000), grid;
  for (auto& p : line) p = Eigen::Vector3f(1.0f, 2.0f, 3.0f) + u(rng) * Eigen::Vector3f(1, 1, 0);
  for (auto& p : plane) p = Eigen::Vector3f(u(rng), u(rng), 4.0f);
  for (int j = 0; j < 40; ++j) {
    for (int i = 0; i < 40; ++i) grid.emplace_back(i * 1.0f, j * 1.0f, 0.0f);  // many ties
  }
  check_against_brute_force(line, 8, 100, 21);
  check_against_brute_force(plane, 8, 100, 22);
  check_against_brute_force(grid, 9, 100, 23);
  for (const int leaf : {1, 2, 64}) {
    const KdTree tree(grid, leaf);
    EXPECT_EQ(tree.nearest(Eigen::Vector3f(10.2f, 20.1f, 3.0f)), 20 * 40 + 10);
  }
}

TEST(KdTree, ConcurrentQueriesMatchSerial) {
  const Cloud pts = random_cloud(20000, 31);
  const Cloud qs = random_cloud(4000, 32);
  const KdTree tree(pts);
  std::vector<std::int64_t> serial(qs.size());
  for (std::size_t i = 0; i < qs.size(); ++i) serial[i] = tree.nearest(qs[i]);
  std::vector<std::int64_t> parallel(qs.size(), -2);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      std::vector<std::uint32_t> idx;
      std::vector<float> d2;
      for (std::size_t i = t; i < qs.size(); i += 4) {
        tree.knn(qs[i], 8, idx, d2);
        parallel[i] = idx.empty() ? -1 : idx[0];
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(parallel, serial);
}

TEST(KdTree, MoveKeepsTheIndexAndRejectsBadLeafSize) {
  const Cloud pts = random_cloud(100, 41);
  KdTree a(pts);
  KdTree b = std::move(a);
  EXPECT_EQ(b.size(), 100u);
  EXPECT_EQ(b.nearest(pts[42]), 42);
  testing::expect_error([&] { KdTree bad(pts, 0); }, ErrorKind::kUsage, "leaf size");
}

}  // namespace
}  // namespace mpuface
