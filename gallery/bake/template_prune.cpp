// Pruning a template grid (template.hpp): the valid voxels no all-valid cell reads are cleared,
// the bricks left without a valid voxel dropped, the others renumbered in index order. Depends
// on nothing but template.hpp, so that the template format (and its fuzz target) can use it.
#include <cstdint>
#include <utility>
#include <vector>

#include "bake/template.hpp"

namespace mpuface {

void prune_grid(TemplateGrid& grid) {
  const std::int64_t n[3] = {grid.bricks[0], grid.bricks[1], grid.bricks[2]};
  const std::int64_t dim[3] = {n[0] * MPU_BRICK_DIM, n[1] * MPU_BRICK_DIM, n[2] * MPU_BRICK_DIM};
  auto code = [&](std::int64_t x, std::int64_t y, std::int64_t z) -> std::int8_t* {
    if (x < 0 || y < 0 || z < 0 || x >= dim[0] || y >= dim[1] || z >= dim[2]) return nullptr;
    const std::int32_t id = grid.brick_index[static_cast<std::size_t>(
        (x >> MPU_BRICK_LOG2) + n[0] * ((y >> MPU_BRICK_LOG2) + n[1] * (z >> MPU_BRICK_LOG2)))];
    if (id < 0) return nullptr;
    const std::int64_t m = MPU_BRICK_DIM - 1;
    return grid.codes.data() + std::int64_t{id} * MPU_BRICK_VOXELS + (x & m) +
           MPU_BRICK_DIM * ((y & m) + MPU_BRICK_DIM * (z & m));
  };
  auto valid_at = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    const std::int8_t* c = code(x, y, z);
    return c != nullptr && *c != MPU_CODE_INVALID;
  };
  // Cells (by lower corner) with 8 valid corners, then the voxels that are a corner of one.
  std::vector<std::uint8_t> keep(grid.codes.size(), 0);
  const std::size_t cells = grid.brick_index.size();
  for (std::size_t cell = 0; cell < cells; ++cell) {
    if (grid.brick_index[cell] < 0) continue;
    const std::int64_t c = static_cast<std::int64_t>(cell);
    const std::int64_t g0[3] = {(c % n[0]) * MPU_BRICK_DIM, (c / n[0] % n[1]) * MPU_BRICK_DIM,
                                (c / (n[0] * n[1])) * MPU_BRICK_DIM};
    for (int v = 0; v < MPU_BRICK_VOXELS; ++v) {
      const std::int64_t x = g0[0] + (v & (MPU_BRICK_DIM - 1));
      const std::int64_t y = g0[1] + ((v >> MPU_BRICK_LOG2) & (MPU_BRICK_DIM - 1));
      const std::int64_t z = g0[2] + (v >> (2 * MPU_BRICK_LOG2));
      bool full = true;
      for (int k = 0; k < 8 && full; ++k)
        full = valid_at(x + (k & 1), y + ((k >> 1) & 1), z + (k >> 2));
      if (!full) continue;
      for (int k = 0; k < 8; ++k) {
        keep[static_cast<std::size_t>(code(x + (k & 1), y + ((k >> 1) & 1), z + (k >> 2)) -
                                      grid.codes.data())] = 1;
      }
    }
  }
  // Renumber the bricks that keep a voxel, in index order.
  std::vector<std::int8_t> codes;
  std::int32_t next = 0;
  for (std::size_t cell = 0; cell < cells; ++cell) {
    const std::int32_t id = grid.brick_index[cell];
    if (id < 0) continue;
    const std::size_t base = static_cast<std::size_t>(id) * MPU_BRICK_VOXELS;
    bool any = false;
    for (int v = 0; v < MPU_BRICK_VOXELS; ++v) any = any || keep[base + v];
    if (!any) {
      grid.brick_index[cell] = MPU_EMPTY_BRICK;
      continue;
    }
    for (int v = 0; v < MPU_BRICK_VOXELS; ++v) {
      codes.push_back(keep[base + v] ? grid.codes[base + v]
                                     : static_cast<std::int8_t>(MPU_CODE_INVALID));
    }
    grid.brick_index[cell] = next++;
  }
  grid.codes = std::move(codes);
}

}  // namespace mpuface
