// The device samplers (kernels/sample_points.cl) against the C++ sampler (gallery/bake), on every
// OpenCL device present: random points around real templates, outside the grid, in empty
// bricks and in invalid voxels (the mirror sampler on the 8^3 bricks, and the ICP kernel's
// one-point and lane samplers on the aproned bricks).
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "match_adaptive_ocl_fixture.hpp"

namespace mpuface {
namespace {

using namespace ocl_test;

// Random points around template `g` (fixed seed): near its surface (scan points moved up to a
// band width), anywhere in its box and 10% beyond (outside the grid, empty bricks), at voxels
// of allocated bricks whose validity bit is clear, exactly on grid samples and brick faces (the
// fast and the general path), and a NaN.
std::vector<Eigen::Vector3f> sampler_points(const TemplateGrid& g, const Scan& scan,
                                            std::mt19937& rng) {
  const Eigen::Vector3i dim(g.bricks[0] * MPU_BRICK_DIM, g.bricks[1] * MPU_BRICK_DIM,
                            g.bricks[2] * MPU_BRICK_DIM);
  std::vector<Eigen::Vector3f> points;
  std::uniform_real_distribution<float> near(-g.band_mm, g.band_mm), unit(0.0f, 1.0f),
      box(-0.1f, 1.1f);
  for (int i = 0; i < 4000; ++i) {
    points.push_back(scan.points[rng() % scan.points.size()] +
                     Eigen::Vector3f(near(rng), near(rng), near(rng)));
  }
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3f u(box(rng), box(rng), box(rng));
    points.push_back(g.origin + u.cwiseProduct(dim.cast<float>()) * g.voxel_mm);
  }
  std::vector<Eigen::Vector3f> invalid;  // grid coordinates of the invalid voxels
  for (int bz = 0; bz < g.bricks[2]; ++bz) {
    for (int by = 0; by < g.bricks[1]; ++by) {
      for (int bx = 0; bx < g.bricks[0]; ++bx) {
        const int id = g.brick_index[bx + g.bricks[0] * (by + g.bricks[1] * bz)];
        if (id < 0) continue;
        for (int v = 0; v < MPU_BRICK_VOXELS; ++v) {
          if (g.codes[id * MPU_BRICK_VOXELS + v] != MPU_CODE_INVALID) continue;
          constexpr int kD = MPU_BRICK_DIM, kM = MPU_BRICK_DIM - 1, kL = MPU_BRICK_LOG2;
          invalid.emplace_back(bx * kD + (v & kM), by * kD + ((v >> kL) & kM),
                               bz * kD + (v >> (2 * kL)));
        }
      }
    }
  }
  for (int i = 0; i < 1000 && !invalid.empty(); ++i) {
    const Eigen::Vector3f c = invalid[rng() % invalid.size()];
    const Eigen::Vector3f f(unit(rng), unit(rng), unit(rng));
    points.push_back(g.origin + (c - (i % 2 ? f : Eigen::Vector3f::Zero())) * g.voxel_mm);
  }
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3i c(rng() % dim.x(), rng() % dim.y(), rng() % dim.z());
    points.push_back(g.origin + c.cast<float>() * g.voxel_mm);
  }
  points.push_back(Eigen::Vector3f::Constant(std::nanf("")));
  return points;
}

// Each device sampler against the C++ sampler: the mirror (8^3 bricks) in everything it
// returns, the ICP kernel's aproned samplers in validity and, where valid, value and gradient.
TEST(MatchAdaptiveOcl, SamplersMatchCppSampler) {
  for (const cl::DeviceInfo& device : devices()) {
    std::mt19937 rng(17);
    cl::Runtime runtime(device);
    std::vector<const TemplateGrid*> grids;
    for (const EnrollResult& e : enrolled()) grids.push_back(&e.tmpl.grid);
    const OclTemplateArena arena(runtime, grids, true);
    for (const OclSamplerKind kind :
         {OclSamplerKind::kMirror, OclSamplerKind::kApron, OclSamplerKind::kLanes}) {
      OclSampler sampler(runtime, kind);
      for (std::size_t item = 0; item < grids.size(); ++item) {
        const TemplateGrid& g = *grids[item];
        const std::vector<Eigen::Vector3f> points =
            sampler_points(g, enrolled()[item].registered, rng);
        const std::vector<TemplateSample> got = sampler.sample(arena, item, points);
        // Counts by kind: valid, outside the grid, in an empty brick, in an allocated brick.
        std::size_t kinds[4] = {0, 0, 0, 0};
        double worst = 0;
        for (std::size_t i = 0; i < points.size(); ++i) {
          const TemplateSample want = sample(g, points[i]);
          ASSERT_EQ(got[i].valid, want.valid) << device.name << " point " << i;
          if (want.valid || kind == OclSamplerKind::kMirror) {
            const double err = std::max(
                double(std::abs(got[i].value - want.value) / std::max(1.0f, std::abs(want.value))),
                double((got[i].gradient - want.gradient).norm()) /
                    std::max(1.0f, want.gradient.norm()));
            worst = std::max(worst, err);
            EXPECT_LE(err, 1e-5) << device.name << " point " << i;
          }
          const Eigen::Vector3f u = (points[i] - g.origin) / g.voxel_mm;
          const Eigen::Array3i b = (u.array() / MPU_BRICK_DIM).floor().cast<int>();
          const bool inside = (u.array() >= 0).all() && (b >= 0).all() && b.x() < g.bricks[0] &&
                              b.y() < g.bricks[1] && b.z() < g.bricks[2];
          const bool empty =
              inside && g.brick_index[b.x() + g.bricks[0] * (b.y() + g.bricks[1] * b.z())] < 0;
          ++kinds[want.valid ? 0 : !inside ? 1 : empty ? 2 : 3];
        }
        std::printf(
            "%s sampler %d template %zu: %zu points: %zu valid, %zu outside the grid, %zu in "
            "empty bricks, %zu invalid in allocated bricks; worst relative difference %.2g\n",
            device.name.c_str(), int(kind), item, points.size(), kinds[0], kinds[1], kinds[2],
            kinds[3], worst);
        for (const std::size_t k : kinds) EXPECT_GT(k, 300u);
      }
    }
  }
}

}  // namespace
}  // namespace mpuface
