// Baking (gallery/bake/bake.cpp) on analytic implicits whose exact distance is known: accuracy,
// gradient, truncation, validity, sparsity, determinism, edge cases and the Newton fallback.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>

#include "bake/bake.hpp"
#include "gallery_bake_shapes.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::code_at;
using testing::kPi;
using testing::Plane;
using testing::random_dir;
using testing::Sphere;
using testing::sphere_grid;
using testing::sphere_samples;

TEST(BakeSphere, AccuracyAndGradientInBand) {
  const TemplateGrid& g = sphere_grid();
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> t(-2.2f, 2.2f);
  double max_err = 0, max_deg = 0, sum_deg = 0, max_norm = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3f dir = random_dir(rng);
    const float d = t(rng);
    const TemplateSample s = sample(g, dir * (50 + d));
    ASSERT_TRUE(s.valid) << "d = " << d;
    max_err = std::max(max_err, std::abs(double(s.value) - d));
    const double cosang = s.gradient.normalized().dot(dir);
    const double deg = std::acos(std::min(1.0, cosang)) * 180 / kPi;
    max_deg = std::max(max_deg, deg);
    sum_deg += deg;
    max_norm = std::max(max_norm, std::abs(s.gradient.norm() - 1.0));
  }
  std::printf(
      "sphere R=50 h=1: max |err| %.4f mm, gradient angle max %.2f mean %.2f deg, "
      "max ||g|-1| %.3f\n",
      max_err, max_deg, sum_deg / 20000, max_norm);
  EXPECT_LT(max_err, 0.05);
  EXPECT_LT(max_deg, 3.0);  // int8 steps of 0.031 mm over 1 mm differences: up to ~2.6 deg
  EXPECT_LT(sum_deg / 20000, 1.0);
  EXPECT_LT(max_norm, 0.05);
}

TEST(BakeSphere, DefaultValidityCoversTheSurface) {
  const TemplateGrid g = bake(Sphere{}, sphere_samples(50));
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> t(-0.7f, 0.7f);
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3f dir = random_dir(rng);
    const float d = t(rng);
    const TemplateSample s = sample(g, dir * (50 + d));
    ASSERT_TRUE(s.valid);
    EXPECT_NEAR(s.value, d, 0.05);
  }
  EXPECT_FALSE(sample(g, Eigen::Vector3f(0, 0, 54.5f)).valid);  // corners > 2.5 mm from samples
}

TEST(BakeSphere, ClampedOutsideTheBand) {
  const TemplateGrid& g = sphere_grid();
  int clamped = 0, inside = 0;
  for (int z = 0; z < MPU_BRICK_DIM * g.bricks[2]; ++z) {
    for (int y = 0; y < MPU_BRICK_DIM * g.bricks[1]; ++y) {
      for (int x = 0; x < MPU_BRICK_DIM * g.bricks[0]; ++x) {
        const int code = code_at(g, x, y, z);
        if (code == 1000) continue;
        const Eigen::Vector3f pos = g.origin + g.voxel_mm * Eigen::Vector3f(x, y, z);
        const double d = pos.cast<double>().norm() - 50;
        if (std::abs(d) > g.band_mm + 0.02) {
          ASSERT_EQ(code, d > 0 ? MPU_CODE_MAX : -MPU_CODE_MAX) << d;
          ++clamped;
        } else if (std::abs(d) < g.band_mm - 0.02) {
          ASSERT_NEAR(code * g.scale_mm, d, 0.5 * g.scale_mm + 1e-4);
          ++inside;
        }
      }
    }
  }
  EXPECT_GT(clamped, 1000);
  EXPECT_GT(inside, 1000);
  std::mt19937 rng(3);
  for (int i = 0; i < 2000; ++i) {
    const float d = (i % 2 ? 1.f : -1.f) * (g.band_mm + 1.8f);
    const TemplateSample s = sample(g, random_dir(rng) * (50 + d));
    if (s.valid) {
      EXPECT_NEAR(s.value, d > 0 ? g.band_mm : -g.band_mm, 1e-5);
    }
  }
}

TEST(BakeSphere, HoleInTheSamplesIsInvalid) {
  const TemplateGrid g = bake(Sphere{}, sphere_samples(50, 40.0));  // cap z > 40 removed
  std::mt19937 rng(4);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3f dir = random_dir(rng);
    const float d = static_cast<float>(i % 11) * 0.2f - 1.0f;
    const TemplateSample s = sample(g, dir * (50 + d));
    if (dir.z() * 50 > 43) {  // >= 3.3 mm from every sample
      EXPECT_FALSE(s.valid) << dir.transpose();
    }
    if (dir.z() * 50 < 35 && std::abs(d) <= 0.6f) {
      EXPECT_TRUE(s.valid) << dir.transpose();
    }
  }
}

TEST(BakeSphere, SparseBricksAndBytesReported) {
  const TemplateGrid& g = sphere_grid();
  const std::size_t dense = g.brick_index.size();
  ASSERT_EQ(dense, std::size_t(g.bricks[0]) * g.bricks[1] * g.bricks[2]);
  EXPECT_EQ(g.codes.size(), g.brick_count() * MPU_BRICK_VOXELS);
  EXPECT_EQ(g.payload_bytes(), dense * 4 + g.brick_count() * MPU_BRICK_VOXELS);
  EXPECT_LT(g.brick_count(), dense / 2);
  // The centre is 50 mm from the surface: no brick there.
  const Eigen::Vector3i c = ((-g.origin) / (MPU_BRICK_DIM * g.voxel_mm)).cast<int>();
  EXPECT_EQ(g.brick_index[c.x() + g.bricks[0] * (c.y() + g.bricks[1] * c.z())], MPU_EMPTY_BRICK);
  std::printf("sphere R=50 h=1: %zu of %zu bricks, %zu bytes\n", g.brick_count(), dense,
              g.payload_bytes());
  RecordProperty("bricks", static_cast<int>(g.brick_count()));
  RecordProperty("bytes", static_cast<int>(g.payload_bytes()));
}

TEST(BakeSphere, DeterministicAcrossThreadCounts) {
  const auto samples = sphere_samples(30);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const TemplateGrid a = bake(Sphere{30}, samples);
  omp_set_num_threads(std::max(2, threads));
  const TemplateGrid b = bake(Sphere{30}, samples);
  const TemplateGrid c = bake(Sphere{30}, samples);
  omp_set_num_threads(threads);
  EXPECT_EQ(a.brick_index, b.brick_index);
  EXPECT_EQ(a.codes, b.codes);
  EXPECT_EQ(b.codes, c.codes);
}

TEST(BakeEdge, OneSamplePlaneAndBadInput) {
  const TemplateGrid one = bake(Sphere{}, {Eigen::Vector3f(0, 0, 50)});
  EXPECT_GT(one.brick_count(), 0u);
  const TemplateSample s1 = sample(one, Eigen::Vector3f(0.2f, -0.3f, 50.4f));
  EXPECT_TRUE(s1.valid);
  EXPECT_NEAR(s1.value, 0.4, 0.05);
  EXPECT_FALSE(sample(one, Eigen::Vector3f(5, 0, 50)).valid);

  std::vector<Eigen::Vector3f> plane;
  for (int x = -20; x <= 20; ++x) {
    for (int y = -20; y <= 20; ++y) plane.emplace_back(x, y, 0.0f);
  }
  const TemplateGrid pg = bake(Plane{}, plane);
  for (float z : {-1.5f, -0.3f, 0.0f, 0.8f}) {
    const TemplateSample s = sample(pg, Eigen::Vector3f(3.3f, -7.1f, z));
    ASSERT_TRUE(s.valid);
    EXPECT_NEAR(s.value, z, 0.02);
    EXPECT_LT((s.gradient - Eigen::Vector3f::UnitZ()).norm(), 0.01);  // 1 mm = 31.75 codes
  }

  testing::expect_error([] { bake(Plane{}, {}); }, ErrorKind::kUsage, "no samples");
  BakeSettings bad;
  bad.voxel_mm = 0;
  testing::expect_error([&] { bake(Plane{}, plane, bad); }, ErrorKind::kUsage, "voxel_mm");
  bad = {};
  bad.voxel_mm = 1e-3f;
  testing::expect_error([&] { bake(Plane{}, plane, bad); }, ErrorKind::kUsage, "too large");
  testing::expect_error([] { bake(Plane{}, {Eigen::Vector3f(NAN, 0, 0)}); }, ErrorKind::kUsage,
                        "not finite");
}

TEST(BakeNewton, ProjectionAndFirstOrderFallback) {
  Sphere sq;
  sq.squared = true;  // f / |grad f| = (r^2 - R^2) / (2 r), Newton gives r - R
  const auto samples = sphere_samples(50);
  BakeSettings s;
  s.validity_radius_mm = 6;  // valid (so stored) 3 mm off the surface
  const TemplateGrid newton = bake(sq, samples, s);
  s.newton_steps = 0;
  const TemplateGrid first = bake(sq, samples, s);
  ASSERT_EQ(newton.brick_index, first.brick_index);
  const Eigen::Vector3f p(0, 0, 53);  // a grid point: r - R = 3, first order 2.915
  const float rel = (p.z() - newton.origin.z()) / newton.voxel_mm;
  ASSERT_FLOAT_EQ(rel, std::round(rel));
  EXPECT_NEAR(sample(newton, p).value, 3.0, 0.5 * newton.scale_mm + 1e-4);
  EXPECT_NEAR(sample(first, p).value, (53.0 * 53 - 2500) / 106, 0.5 * first.scale_mm + 1e-4);

  Sphere partial;
  partial.uncovered_x = 10;  // voxels where f does not reach are invalid
  const TemplateGrid pg = bake(partial, samples);
  EXPECT_FALSE(sample(pg, Eigen::Vector3f(50, 0, 0)).valid);
  EXPECT_TRUE(sample(pg, Eigen::Vector3f(-50.2f, 0, 0)).valid);
}

// Pruning keeps every sample: the pruned and the unpruned grid of the same bake give the same
// value, gradient and validity everywhere, while the pruned one keeps only voxels that some
// all-valid cell reads, and no brick without one.
TEST(BakePrune, SamplesUnchangedAndOnlyReadVoxelsKept) {
  const auto samples = sphere_samples(50);
  BakeSettings s;
  s.validity_radius_mm = 2.5f;
  s.voxel_mm = 1.5f;
  const TemplateGrid pruned = bake(Sphere{}, samples, s);
  s.prune = false;
  const TemplateGrid full = bake(Sphere{}, samples, s);
  ASSERT_EQ(pruned.bricks, full.bricks);
  EXPECT_LT(pruned.brick_count(), full.brick_count());
  EXPECT_GT(testing::compare_sphere_samples(pruned, full, 7, 20000, 5.0f), 5000);
  // Every valid voxel of the pruned grid is a corner of a cell with 8 valid corners.
  constexpr int kD = MPU_BRICK_DIM;
  const int nx = kD * pruned.bricks[0], ny = kD * pruned.bricks[1], nz = kD * pruned.bricks[2];
  auto ok = [&](int x, int y, int z) {
    return x >= 0 && y >= 0 && z >= 0 && x < nx && y < ny && z < nz &&
           code_at(pruned, x, y, z) != 1000;
  };
  std::size_t kept = 0;
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        if (!ok(x, y, z)) continue;
        ++kept;
        bool read = false;
        for (int c = 0; c < 8 && !read; ++c) {  // the 8 cells with (x, y, z) as a corner
          const int x0 = x - (c & 1), y0 = y - ((c >> 1) & 1), z0 = z - (c >> 2);
          bool all = true;
          for (int k = 0; k < 8 && all; ++k)
            all = ok(x0 + (k & 1), y0 + ((k >> 1) & 1), z0 + (k >> 2));
          read = all;
        }
        ASSERT_TRUE(read) << x << " " << y << " " << z;
      }
    }
  }
  EXPECT_GT(kept, 0u);
  for (std::size_t b = 0; b < pruned.brick_count(); ++b) {
    bool any = false;
    for (int v = 0; v < MPU_BRICK_VOXELS; ++v) {
      any = any || pruned.codes[b * MPU_BRICK_VOXELS + v] != MPU_CODE_INVALID;
    }
    EXPECT_TRUE(any) << "brick " << b << " has no valid voxel";
  }
  std::printf("sphere R=50 h=1.5: %zu bricks pruned to %zu (%zu -> %zu payload bytes)\n",
              full.brick_count(), pruned.brick_count(), full.payload_bytes(),
              pruned.payload_bytes());
}

}  // namespace
}  // namespace mpuface
