// The aproned device bricks (kernels/template_apron.h) built from a template's 4^3 bricks: each
// allocated brick with its +x, +y, +z neighbours' first voxel layer, MPU_APRON_INVALID where a
// neighbour is empty or beyond the grid (the templates' own invalid code elsewhere). A cell's 8
// corners then always lie in one aproned brick, and the sample equals gallery/bake/sampler.cpp's:
// the same 8 codes when they are all valid, and an invalid sample exactly when a corner is
// invalid or its brick empty. A brick in which no cell has 8 valid corners (its valid voxels are
// only the far corners of its -x, -y, -z neighbours' cells: a fifth of a face's bricks) is left
// out of the device copy, its index entry empty: every sample stays the same.
#include <algorithm>
#include <cstring>
#include <vector>

#include "match/adaptive_ocl.hpp"
#include "template_apron.h"

namespace mpuface {

namespace {

// The brick's 5^3 apron: its codes and its +x, +y, +z neighbours' first layer (invalid where a
// neighbour is empty or beyond the grid).
void fill_apron(const TemplateGrid& g, int bx, int by, int bz, std::int8_t* dst) {
  const int nx = g.bricks[0], ny = g.bricks[1], nz = g.bricks[2];
  // The brick itself and its +x, +y, +z neighbours (-1: empty or beyond the grid), by
  // (dz, dy, dx) in {0, 1}^3: the sources of the 5^3 voxels.
  int source[8];
  for (int n = 0; n < 8; ++n) {
    const int x = bx + (n & 1), y = by + ((n >> 1) & 1), z = bz + (n >> 2);
    source[n] = x < nx && y < ny && z < nz
                    ? g.brick_index[static_cast<std::size_t>(x + nx * (y + ny * z))]
                    : -1;
  }
  std::fill(dst, dst + MPU_APRON_STRIDE, static_cast<std::int8_t>(MPU_APRON_INVALID));
  const int m = MPU_BRICK_DIM - 1;
  for (int z = 0; z < MPU_APRON_DIM; ++z) {
    for (int y = 0; y < MPU_APRON_DIM; ++y) {
      // x = 0..3 from the brick below x = 4, x = 4 from its +x neighbour.
      const int s = 2 * (y >> MPU_BRICK_LOG2) + 4 * (z >> MPU_BRICK_LOG2);
      const std::size_t from =
          static_cast<std::size_t>(MPU_BRICK_DIM * ((y & m) + MPU_BRICK_DIM * (z & m)));
      std::int8_t* row = dst + MPU_APRON_ROW * y + MPU_APRON_SLICE * z;
      if (source[s] >= 0) {
        std::memcpy(row,
                    g.codes.data() + static_cast<std::size_t>(source[s]) * MPU_BRICK_VOXELS + from,
                    MPU_BRICK_DIM);
      }
      if (source[s + 1] >= 0) {
        row[MPU_BRICK_DIM] =
            g.codes[static_cast<std::size_t>(source[s + 1]) * MPU_BRICK_VOXELS + from];
      }
    }
  }
}

// Whether some cell based in the aproned brick has 8 valid corners: else no sample ever reads it.
bool has_valid_cell(const std::int8_t* apron) {
  for (int z = 0; z < MPU_BRICK_DIM; ++z) {
    for (int y = 0; y < MPU_BRICK_DIM; ++y) {
      for (int x = 0; x < MPU_BRICK_DIM; ++x) {
        const std::int8_t* p = apron + x + MPU_APRON_ROW * y + MPU_APRON_SLICE * z;
        bool all = true;
        for (int k = 0; k < 8 && all; ++k) {
          all = p[(k & 1) + MPU_APRON_ROW * ((k >> 1) & 1) + MPU_APRON_SLICE * (k >> 2)] !=
                MPU_APRON_INVALID;
        }
        if (all) return true;
      }
    }
  }
  return false;
}

}  // namespace

std::vector<std::int32_t> apron_brick_ids(const TemplateGrid& g, std::int32_t& count) {
  std::vector<std::int32_t> ids(g.brick_count(), -1);
  count = 0;
  const int nx = g.bricks[0], ny = g.bricks[1], nz = g.bricks[2];
  std::int8_t apron[MPU_APRON_STRIDE];
  for (int bz = 0; bz < nz; ++bz) {
    for (int by = 0; by < ny; ++by) {
      for (int bx = 0; bx < nx; ++bx) {
        const int id = g.brick_index[static_cast<std::size_t>(bx + nx * (by + ny * bz))];
        if (id < 0) continue;
        fill_apron(g, bx, by, bz, apron);
        if (has_valid_cell(apron)) ids[static_cast<std::size_t>(id)] = count++;
      }
    }
  }
  return ids;
}

void write_apron_bricks(const TemplateGrid& g, const std::vector<std::int32_t>& apron_id,
                        std::int8_t* out) {
  const int nx = g.bricks[0], ny = g.bricks[1], nz = g.bricks[2];
  for (int bz = 0; bz < nz; ++bz) {
    for (int by = 0; by < ny; ++by) {
      for (int bx = 0; bx < nx; ++bx) {
        const int id = g.brick_index[static_cast<std::size_t>(bx + nx * (by + ny * bz))];
        if (id < 0 || apron_id[static_cast<std::size_t>(id)] < 0) continue;
        fill_apron(g, bx, by, bz,
                   out + static_cast<std::size_t>(apron_id[static_cast<std::size_t>(id)]) *
                             MPU_APRON_STRIDE);
      }
    }
  }
}

}  // namespace mpuface
