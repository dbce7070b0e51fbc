// What the gallery-store tests enroll: a one-brick template (enough for the store, which never
// samples it) and a six-point patch as its registered scan.
#pragma once

#include <string>

#include "bake/template.hpp"
#include "mpuface/scan.hpp"

namespace mpuface::testing {

// Codes seed % 100, origin (seed, 0, 0), source "scanSEED.ply" with hash `seed`.
inline Template one_brick(int seed) {
  Template t;
  t.grid.voxel_mm = 2.0f;
  t.grid.band_mm = 4.0f;
  t.grid.scale_mm = t.grid.band_mm / MPU_CODE_MAX;
  t.grid.origin = Eigen::Vector3f(static_cast<float>(seed), 0, 0);
  t.grid.bricks = {1, 1, 1};
  t.grid.brick_index = {0};
  t.grid.codes.assign(MPU_BRICK_VOXELS, static_cast<std::int8_t>(seed % 100));
  t.meta.source_name = "scan" + std::to_string(seed) + ".ply";
  t.meta.source_hash = static_cast<std::uint64_t>(seed);
  return t;
}

inline Scan patch(float z) {
  Scan s;
  for (int i = 0; i < 6; ++i) s.points.emplace_back(static_cast<float>(i), 2.0f * i, z);
  s.normals.assign(s.points.size(), Eigen::Vector3f::UnitZ());
  return s;
}

}  // namespace mpuface::testing
