// The template sampler (gallery/bake/sampler.cpp) and the arena (arena.cpp): the layout
// constants, the analytic gradient, and sampling through the packed arena the way a kernel does.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bake/arena.hpp"
#include "bake/bake.hpp"
#include "gallery_bake_shapes.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::code_at;
using testing::random_dir;
using testing::Sphere;
using testing::sphere_grid;
using testing::sphere_samples;

TEST(BakeLayout, SharedConstantsUsedConsistently) {
  static_assert(MPU_BRICK_DIM == 1 << MPU_BRICK_LOG2);
  static_assert(MPU_BRICK_VOXELS == MPU_BRICK_DIM * MPU_BRICK_DIM * MPU_BRICK_DIM);
  static_assert(MPU_CODE_INVALID < -MPU_CODE_MAX);
  const TemplateGrid& g = sphere_grid();
  EXPECT_FLOAT_EQ(g.scale_mm, g.band_mm / MPU_CODE_MAX);
  // Every grid sample of an allocated brick: the code is the distance at origin + g h (x fastest
  // within the brick), and the sampler returns exactly that code at the grid point.
  int checked = 0;
  constexpr int kD = MPU_BRICK_DIM;
  for (int z = kD; z < kD * g.bricks[2] - kD; z += 3) {
    for (int y = kD; y < kD * g.bricks[1] - kD; y += 5) {
      for (int x = kD; x < kD * g.bricks[0] - kD; x += 1) {
        const int code = code_at(g, x, y, z);
        if (code == 1000) continue;
        const Eigen::Vector3f pos = g.origin + g.voxel_mm * Eigen::Vector3f(x, y, z);
        const double d = std::clamp(pos.cast<double>().norm() - 50, -4.0, 4.0);
        ASSERT_NEAR(code * g.scale_mm, d, 0.5 * g.scale_mm + 1e-4);
        const TemplateSample s = sample(g, pos);
        if (!s.valid) continue;
        ++checked;
        ASSERT_NEAR(s.value, code * g.scale_mm, 1e-4);
      }
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(Sampler, AnalyticGradientMatchesFiniteDifferences) {
  const TemplateGrid& g = sphere_grid();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> frac(0.1f, 0.9f);
  for (int i = 0; i < 1000; ++i) {
    Eigen::Vector3f p = random_dir(rng) * (50 + frac(rng) - 0.5f);
    const Eigen::Vector3f u = ((p - g.origin) / g.voxel_mm).array().floor();
    p = g.origin + g.voxel_mm * (u + Eigen::Vector3f(frac(rng), frac(rng), frac(rng)));
    const TemplateSample s = sample(g, p);
    ASSERT_TRUE(s.valid);
    for (int a = 0; a < 3; ++a) {
      const float e = 0.02f;
      const float fd = (sample(g, p + e * Eigen::Vector3f::Unit(a)).value -
                        sample(g, p - e * Eigen::Vector3f::Unit(a)).value) /
                       (2 * e);
      EXPECT_NEAR(s.gradient[a], fd, 2e-3);
    }
  }
}

// The way a kernel samples the arena: header fields, global brick ids, flat arrays.
TemplateSample arena_sample(const TemplateArena& a, int t, const Eigen::Vector3f& p) {
  const ArenaHeader& h = a.headers[t];
  TemplateSample out;
  out.value = h.band_mm;
  float u[3], w[3];
  int gi[3];
  for (int k = 0; k < 3; ++k) {
    u[k] = (p[k] - h.origin[k]) * (1.0f / h.voxel_mm);
    if (!(u[k] >= 0.0f && u[k] < (float)(h.bricks[k] * MPU_BRICK_DIM - 1))) return out;
    gi[k] = (int)u[k];
    w[k] = u[k] - (float)gi[k];
  }
  float c[8];
  int ok = 1;
  for (int corner = 0; corner < 8; ++corner) {
    const int x = gi[0] + (corner & 1), y = gi[1] + ((corner >> 1) & 1), z = gi[2] + (corner >> 2);
    constexpr int kL = MPU_BRICK_LOG2, kM = MPU_BRICK_DIM - 1, kD = MPU_BRICK_DIM;
    const int local = a.brick_index[h.index_offset + (x >> kL) +
                                    h.bricks[0] * ((y >> kL) + h.bricks[1] * (z >> kL))];
    if (local < 0) return out;
    const int brick = local + (int)h.brick_offset;
    const int v = (x & kM) + kD * ((y & kM) + kD * (z & kM));
    c[corner] = (float)a.codes[brick * MPU_BRICK_VOXELS + v];
    ok &= a.codes[brick * MPU_BRICK_VOXELS + v] != MPU_CODE_INVALID;
  }
  const float x00 = c[0] + w[0] * (c[1] - c[0]), x10 = c[2] + w[0] * (c[3] - c[2]);
  const float x01 = c[4] + w[0] * (c[5] - c[4]), x11 = c[6] + w[0] * (c[7] - c[6]);
  const float y0 = x00 + w[1] * (x10 - x00), y1 = x01 + w[1] * (x11 - x01);
  const float e0 = (c[1] - c[0]) + w[1] * ((c[3] - c[2]) - (c[1] - c[0]));
  const float e1 = (c[5] - c[4]) + w[1] * ((c[7] - c[6]) - (c[5] - c[4]));
  const float gs = h.scale_mm * (1.0f / h.voxel_mm);
  out.value = (y0 + w[2] * (y1 - y0)) * h.scale_mm;
  out.gradient =
      Eigen::Vector3f((e0 + w[2] * (e1 - e0)) * gs,
                      ((x10 - x00) + w[2] * ((x11 - x01) - (x10 - x00))) * gs, (y1 - y0) * gs);
  out.valid = ok != 0;
  return out;
}

TEST(Arena, SamplingThroughTheArenaEqualsTheGrid) {
  BakeSettings coarse;
  coarse.voxel_mm = 1.5f;
  const TemplateGrid a = bake(Sphere{30}, sphere_samples(30));
  const TemplateGrid b = bake(Sphere{20}, sphere_samples(20), coarse);
  const TemplateGrid& c = sphere_grid();
  const TemplateArena arena = pack_arena({&a, &b, &c});
  ASSERT_EQ(arena.headers.size(), 3u);
  EXPECT_EQ(arena.headers[1].index_offset, a.brick_index.size());
  EXPECT_EQ(arena.headers[2].brick_offset, a.brick_count() + b.brick_count());
  EXPECT_EQ(arena.codes.size(),
            (a.brick_count() + b.brick_count() + c.brick_count()) * MPU_BRICK_VOXELS);
  EXPECT_EQ(arena.bytes(),
            3 * sizeof(ArenaHeader) + a.payload_bytes() + b.payload_bytes() + c.payload_bytes());
  const TemplateArena again = pack_arena({&a, &b, &c});
  EXPECT_EQ(again.codes, arena.codes);
  EXPECT_EQ(again.brick_index, arena.brick_index);
  const TemplateArena no_codes = pack_arena({&a, &b, &c}, false);  // the same but the codes
  EXPECT_TRUE(no_codes.codes.empty());
  EXPECT_EQ(no_codes.brick_index, arena.brick_index);
  EXPECT_EQ(no_codes.headers[2].brick_offset, arena.headers[2].brick_offset);
  const TemplateGrid* grids[3] = {&a, &b, &c};
  const float radii[3] = {30, 20, 50};
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> t(-6, 6);
  int valid = 0;
  for (int i = 0; i < 30000; ++i) {
    const int k = i % 3;
    const Eigen::Vector3f p = random_dir(rng) * (radii[k] + t(rng));
    const TemplateSample want = sample(*grids[k], p), got = arena_sample(arena, k, p);
    ASSERT_EQ(got.valid, want.valid);
    ASSERT_EQ(got.value, want.value);
    ASSERT_EQ(got.gradient, want.gradient);
    valid += want.valid;
  }
  EXPECT_GT(valid, 3000);
  EXPECT_EQ(pack_arena({}).bytes(), 0u);
  testing::expect_error([] { pack_arena({nullptr}); }, ErrorKind::kUsage, "null");
}

}  // namespace
}  // namespace mpuface
