// The aproned device bricks (kernels/template_apron.h) built from a template's 8^3 bricks: each
// allocated brick with its +x, +y, +z neighbours' first voxel layer, invalid voxels marked by
// the MPU_APRON_INVALID code. A cell's 8 corners then always lie in one aproned brick, and the
// sample equals gallery/bake/sampler.cpp's: the same 8 codes when they are all valid, and an
// invalid sample exactly when a corner is invalid or its brick empty.
#include <algorithm>
#include <string>

#include "match/adaptive_ocl.hpp"
#include "mpuface/error.hpp"
#include "template_apron.h"

namespace mpuface {

namespace {

[[noreturn]] void throw_sentinel(std::size_t item) {
  throw Error(ErrorKind::kParse, "adaptive: template " + std::to_string(item) + " has the code " +
                                     std::to_string(MPU_APRON_INVALID) +
                                     " in a valid voxel (baked codes are within +-" +
                                     std::to_string(MPU_CODE_MAX) + ")");
}

// Row (y, z) of an 8^3 brick, voxels x0 .. x0 + count - 1, into dst: the code where the
// validity bit is set, MPU_APRON_INVALID elsewhere.
void copy_row(const TemplateGrid& g, std::size_t item, int brick, int y, int z, int x0, int count,
              std::int8_t* dst) {
  const std::size_t b = static_cast<std::size_t>(brick);
  const int row = MPU_BRICK_DIM * (y + MPU_BRICK_DIM * z);
  const std::uint8_t bits = g.valid[b * MPU_BRICK_MASK_BYTES + static_cast<std::size_t>(row >> 3)];
  const std::int8_t* codes = g.codes.data() + b * MPU_BRICK_VOXELS + row;
  for (int x = 0; x < count; ++x) {
    const std::int8_t c = codes[x0 + x];
    const bool valid = (bits >> (x0 + x)) & 1;
    if (valid && c == MPU_APRON_INVALID) throw_sentinel(item);
    dst[x] = valid ? c : static_cast<std::int8_t>(MPU_APRON_INVALID);
  }
}

}  // namespace

void write_apron_bricks(const TemplateGrid& g, std::size_t item, std::int8_t* out) {
  const int nx = g.bricks[0], ny = g.bricks[1], nz = g.bricks[2];
  for (int bz = 0; bz < nz; ++bz) {
    for (int by = 0; by < ny; ++by) {
      for (int bx = 0; bx < nx; ++bx) {
        const int id = g.brick_index[static_cast<std::size_t>(bx + nx * (by + ny * bz))];
        if (id < 0) continue;
        // The brick itself and its +x, +y, +z neighbours (-1: empty or beyond the grid), by
        // (dz, dy, dx) in {0, 1}^3: the sources of the 9^3 voxels.
        int source[8];
        for (int n = 0; n < 8; ++n) {
          const int x = bx + (n & 1), y = by + ((n >> 1) & 1), z = bz + (n >> 2);
          source[n] = x < nx && y < ny && z < nz
                          ? g.brick_index[static_cast<std::size_t>(x + nx * (y + ny * z))]
                          : -1;
        }
        std::int8_t* dst = out + static_cast<std::size_t>(id) * MPU_APRON_STRIDE;
        std::fill(dst, dst + MPU_APRON_STRIDE, static_cast<std::int8_t>(MPU_APRON_INVALID));
        for (int z = 0; z < MPU_APRON_DIM; ++z) {
          for (int y = 0; y < MPU_APRON_DIM; ++y) {
            // x = 0..7 from the brick below x = 8, x = 8 from its +x neighbour.
            const int s = 2 * (y >> 3) + 4 * (z >> 3);
            std::int8_t* row = dst + MPU_APRON_ROW * y + MPU_APRON_SLICE * z;
            if (source[s] >= 0) copy_row(g, item, source[s], y & 7, z & 7, 0, MPU_BRICK_DIM, row);
            if (source[s + 1] >= 0) {
              copy_row(g, item, source[s + 1], y & 7, z & 7, 0, 1, row + MPU_BRICK_DIM);
            }
          }
        }
      }
    }
  }
}

}  // namespace mpuface
