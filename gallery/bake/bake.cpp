// Baking an implicit into a sparse brick grid (docs/design/mpu-implicits.md section 4).
//
// 1. Box: the samples' bounding box plus margin_mm, its origin snapped to the world brick lattice
//    (multiples of 8 h), whole bricks along each axis.
// 2. Allocation: a brick is allocated when its voxel box comes within band_mm + sqrt(3) h of an
//    input sample (the samples lie on f = 0). That reach is what a trilinear fetch needs: every
//    cell with a corner inside the band has all 8 corners allocated. Only those bricks are ever
//    evaluated; the dense box is not.
// 3. Distance: each grid sample is Newton-projected onto f = 0 and stores sign(f) |x - x*|,
//    clamped to +-band; when Newton fails (no steps, a vanishing gradient, an uncovered iterate,
//    or a residual above a quarter code step) it stores f / |grad f| instead. A voxel whose
//    f / |grad f| exceeds 1.5 band is stored truncated without projecting.
// 4. Validity: a voxel is valid when an input sample lies within validity_radius_mm and f covers
//    it. Each brick asks the kd-tree for the samples near it and splats their balls; only valid
//    voxels are evaluated, the others get MPU_CODE_INVALID.
// 5. Pruning: a valid voxel that is a corner of no cell with 8 valid corners can never be read
//    (a sample needs all 8), so it is cleared, and bricks left without a valid voxel are dropped.
//    Every sample of the grid is the same before and after; the bytes are about 40% fewer.
// Bricks are numbered in index order (x fastest) and each is written by one OpenMP thread, so the
// output does not depend on the thread count.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

#include "bake/bake.hpp"
#include "geometry/kdtree.hpp"
#include "mpuface/error.hpp"

namespace mpuface {
namespace {

constexpr std::int64_t kMaxBricksPerAxis = 4096;
constexpr std::int64_t kMaxDenseBricks = static_cast<std::int64_t>(kMaxTemplateIndexCells);
constexpr double kSkipNewtonBeyond = 1.5;  // x band, on the first-order distance
constexpr double kConverged = 0.04;        // x tolerance (a quarter code step): 0.01 code step

void check_settings(const std::vector<Eigen::Vector3f>& samples, const BakeSettings& s) {
  auto usage = [](const std::string& what) { throw Error(ErrorKind::kUsage, "bake: " + what); };
  if (samples.empty()) usage("no samples to bake around");
  if (!(std::isfinite(s.voxel_mm) && s.voxel_mm > 0)) usage("voxel_mm must be positive");
  if (!(std::isfinite(s.band_mm) && s.band_mm > 0)) usage("band_mm must be positive");
  if (!(std::isfinite(s.validity_radius_mm) && s.validity_radius_mm >= 0)) {
    usage("validity_radius_mm must not be negative");
  }
  if (!(std::isfinite(s.margin_mm) && s.margin_mm >= 0)) usage("margin_mm must not be negative");
  if (s.newton_steps < 0 || s.newton_steps > 100) usage("newton_steps must be in [0, 100]");
  for (const Eigen::Vector3f& p : samples) {
    if (!p.allFinite()) usage("a sample is not finite");
  }
}

// Signed distance at x0 (see the header comment), clamped to +-band; covered = f reaches x0.
std::pair<double, bool> distance_at(const Implicit& f, const Eigen::Vector3d& x0, int steps,
                                    double band, double tolerance) {
  const ImplicitEval e0 = f.evaluate(x0);
  if (!e0.covered || !std::isfinite(e0.value) || !e0.gradient.allFinite()) return {band, false};
  const double sign = e0.value >= 0 ? 1.0 : -1.0;
  const double g0 = e0.gradient.norm();
  const double first_order = g0 > 0 ? e0.value / g0 : sign * band;
  // Far outside the band to first order: truncated without projecting (62% of the voxels of a
  // face-sized bake are truncated; this skips the Newton steps of most of them).
  if (std::abs(first_order) >= kSkipNewtonBeyond * band) return {sign * band, true};
  Eigen::Vector3d x = x0;
  ImplicitEval e = e0;
  bool ok = steps > 0;
  for (int k = 0; k < steps && ok; ++k) {
    const double g2 = e.gradient.squaredNorm();
    if (!(g2 > 1e-24)) {
      ok = false;
      break;
    }
    if (std::abs(e.value) <= kConverged * tolerance * std::sqrt(g2)) break;  // converged
    x -= (e.value / g2) * e.gradient;
    e = f.evaluate(x);
    ok = e.covered && std::isfinite(e.value) && e.gradient.allFinite();
  }
  if (ok) {
    const double g = e.gradient.norm();
    ok = g > 0 && std::abs(e.value) <= tolerance * g;
  }
  const double d = ok ? sign * (x - x0).norm() : first_order;
  return {std::clamp(d, -band, band), true};
}

using Dims = std::array<std::int64_t, 3>;  // bricks along x, y, z

// 1. Box: the samples' bounding box plus the margin, the origin on the world brick lattice.
Dims place_box(TemplateGrid& grid, const std::vector<Eigen::Vector3f>& samples,
               const BakeSettings& settings) {
  const double h = settings.voxel_mm;
  const double brick_mm = h * MPU_BRICK_DIM;
  Eigen::Vector3f lo = samples[0], hi = samples[0];
  for (const Eigen::Vector3f& p : samples) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  Dims n{};
  for (int a = 0; a < 3; ++a) {
    const double lo_mm = static_cast<double>(lo[a]) - settings.margin_mm;
    const double hi_mm = static_cast<double>(hi[a]) + settings.margin_mm;
    grid.origin[a] = static_cast<float>(std::floor(lo_mm / brick_mm) * brick_mm);
    const double samples_needed = (hi_mm - grid.origin[a]) / h + 1.0;
    const double bricks = std::ceil(samples_needed / MPU_BRICK_DIM);
    if (!(bricks <= static_cast<double>(kMaxBricksPerAxis))) {
      throw Error(ErrorKind::kUsage,
                  "bake: box too large for voxel_mm " + std::to_string(settings.voxel_mm) + " (" +
                      std::to_string(static_cast<long long>(std::min(bricks, 1e15))) +
                      " bricks along one axis)");
    }
    n[a] = std::max<std::int64_t>(1, static_cast<std::int64_t>(bricks));
    grid.bricks[a] = static_cast<std::int32_t>(n[a]);
  }
  if (n[0] * n[1] * n[2] > kMaxDenseBricks) {
    throw Error(ErrorKind::kUsage, "bake: brick index too large; raise voxel_mm");
  }
  return n;
}

// 2. Allocation: the bricks whose voxel box lies within `reach` of a sample get ids in index
// order (x fastest); returns the index cell of every brick id.
std::vector<std::int64_t> allocate_bricks(TemplateGrid& grid,
                                          const std::vector<Eigen::Vector3f>& samples,
                                          const BakeSettings& settings, const Dims& n) {
  const double h = settings.voxel_mm;
  const double brick_mm = h * MPU_BRICK_DIM;
  const double reach = settings.band_mm + std::sqrt(3.0) * h;
  const double box_mm = (MPU_BRICK_DIM - 1) * h;
  std::vector<std::uint8_t> near(static_cast<std::size_t>(n[0] * n[1] * n[2]), 0);
  for (const Eigen::Vector3f& p : samples) {
    std::int64_t b_lo[3], b_hi[3];
    double q[3];
    for (int a = 0; a < 3; ++a) {
      q[a] = static_cast<double>(p[a]) - grid.origin[a];
      b_lo[a] =
          std::max<std::int64_t>(0, std::llround(std::ceil((q[a] - reach - box_mm) / brick_mm)));
      b_hi[a] =
          std::min<std::int64_t>(n[a] - 1, std::llround(std::floor((q[a] + reach) / brick_mm)));
    }
    for (std::int64_t bz = b_lo[2]; bz <= b_hi[2]; ++bz) {
      for (std::int64_t by = b_lo[1]; by <= b_hi[1]; ++by) {
        for (std::int64_t bx = b_lo[0]; bx <= b_hi[0]; ++bx) {
          const std::int64_t b[3] = {bx, by, bz};
          double d2 = 0;
          for (int a = 0; a < 3; ++a) {
            const double start = b[a] * brick_mm;
            const double gap = std::max({0.0, start - q[a], q[a] - (start + box_mm)});
            d2 += gap * gap;
          }
          if (d2 <= reach * reach) near[static_cast<std::size_t>(bx + n[0] * (by + n[1] * bz))] = 1;
        }
      }
    }
  }
  grid.brick_index.assign(near.size(), MPU_EMPTY_BRICK);
  std::vector<std::int64_t> brick_cell;
  for (std::size_t c = 0; c < near.size(); ++c) {
    if (!near[c]) continue;
    grid.brick_index[c] = static_cast<std::int32_t>(brick_cell.size());
    brick_cell.push_back(static_cast<std::int64_t>(c));
  }
  if (brick_cell.size() > 0x7FFFFFFFu / MPU_BRICK_VOXELS) {
    throw Error(ErrorKind::kUsage, "bake: too many bricks; raise voxel_mm");
  }
  return brick_cell;
}

// 4. Validity of one brick (first grid sample g0): the balls of the samples near it, splatted.
void splat_validity(const KdTree& tree, const std::vector<Eigen::Vector3f>& samples,
                    const Eigen::Vector3d& origin, double h, double r, float query_r,
                    const std::int64_t g0[3], std::vector<std::uint32_t>& hits,
                    std::uint8_t* valid) {  // one byte a voxel
  Eigen::Vector3f center;
  for (int a = 0; a < 3; ++a) {
    center[a] = static_cast<float>(origin[a] + (g0[a] + 0.5 * (MPU_BRICK_DIM - 1)) * h);
  }
  tree.radius(center, query_r, hits);
  for (std::uint32_t hit : hits) {
    const Eigen::Vector3d q = (samples[hit].cast<double>() - origin) / h;
    const double rv = r / h;
    int lo_v[3], hi_v[3];
    for (int a = 0; a < 3; ++a) {
      lo_v[a] = static_cast<int>(std::max<double>(0, std::ceil(q[a] - rv - g0[a])));
      hi_v[a] =
          static_cast<int>(std::min<double>(MPU_BRICK_DIM - 1, std::floor(q[a] + rv - g0[a])));
    }
    for (int z = lo_v[2]; z <= hi_v[2]; ++z) {
      for (int y = lo_v[1]; y <= hi_v[1]; ++y) {
        for (int x = lo_v[0]; x <= hi_v[0]; ++x) {
          const Eigen::Vector3d d(g0[0] + x - q[0], g0[1] + y - q[1], g0[2] + z - q[2]);
          if (d.squaredNorm() * h * h > r * r) continue;
          valid[x + MPU_BRICK_DIM * (y + MPU_BRICK_DIM * z)] = 1;
        }
      }
    }
  }
}

// 3. Distances of one brick's valid voxels; the others, and those f does not cover, are invalid.
void brick_distances(const Implicit& f, const TemplateGrid& grid, const BakeSettings& settings,
                     const Eigen::Vector3d& origin, const std::int64_t g0[3], double tolerance,
                     const std::uint8_t* valid, std::int8_t* codes) {
  const double h = settings.voxel_mm;
  for (int v = 0; v < MPU_BRICK_VOXELS; ++v) {
    if (!valid[v]) {
      codes[v] = static_cast<std::int8_t>(MPU_CODE_INVALID);
      continue;
    }
    const int x = v & (MPU_BRICK_DIM - 1);
    const int y = (v >> MPU_BRICK_LOG2) & (MPU_BRICK_DIM - 1);
    const int z = v >> (2 * MPU_BRICK_LOG2);
    const Eigen::Vector3d pos =
        origin + h * Eigen::Vector3d(static_cast<double>(g0[0] + x), static_cast<double>(g0[1] + y),
                                     static_cast<double>(g0[2] + z));
    const auto [d, covered] =
        distance_at(f, pos, settings.newton_steps, settings.band_mm, tolerance);
    const long code = std::lround(d / grid.scale_mm);
    codes[v] = covered
                   ? static_cast<std::int8_t>(std::clamp<long>(code, -MPU_CODE_MAX, MPU_CODE_MAX))
                   : static_cast<std::int8_t>(MPU_CODE_INVALID);
  }
}

}  // namespace

TemplateGrid bake(const Implicit& f, const std::vector<Eigen::Vector3f>& samples,
                  const BakeSettings& settings) {
  check_settings(samples, settings);
  const double h = settings.voxel_mm;
  TemplateGrid grid;
  grid.voxel_mm = settings.voxel_mm;
  grid.band_mm = settings.band_mm;
  grid.scale_mm = settings.band_mm / static_cast<float>(MPU_CODE_MAX);
  const Dims n = place_box(grid, samples, settings);
  const std::vector<std::int64_t> brick_cell = allocate_bricks(grid, samples, settings, n);
  grid.codes.assign(brick_cell.size() * MPU_BRICK_VOXELS, 0);

  // 3 + 4. Distances and validity, one brick per iteration.
  const KdTree tree(samples);
  const double box_mm = (MPU_BRICK_DIM - 1) * h;
  const double r = settings.validity_radius_mm;
  const float query_r = static_cast<float>(0.5 * box_mm * std::sqrt(3.0) + r + 1e-3);
  const double tolerance = 0.25 * grid.scale_mm;
  const Eigen::Vector3d origin = grid.origin.cast<double>();
  const std::int64_t bricks_total = static_cast<std::int64_t>(brick_cell.size());
#pragma omp parallel
  {
    std::vector<std::uint32_t> hits;
    std::uint8_t valid[MPU_BRICK_VOXELS];
#pragma omp for schedule(dynamic, 8)
    for (std::int64_t id = 0; id < bricks_total; ++id) {
      const std::int64_t cell = brick_cell[static_cast<std::size_t>(id)];
      const std::int64_t g0[3] = {(cell % n[0]) * MPU_BRICK_DIM,
                                  (cell / n[0] % n[1]) * MPU_BRICK_DIM,
                                  (cell / (n[0] * n[1])) * MPU_BRICK_DIM};
      std::fill(valid, valid + MPU_BRICK_VOXELS, std::uint8_t{0});
      splat_validity(tree, samples, origin, h, r, query_r, g0, hits, valid);
      brick_distances(f, grid, settings, origin, g0, tolerance, valid,
                      grid.codes.data() + id * MPU_BRICK_VOXELS);
    }
  }
  if (settings.prune) prune_grid(grid);
  return grid;
}

}  // namespace mpuface
