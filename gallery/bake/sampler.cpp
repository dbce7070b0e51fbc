// The C++ template sampler: trilinear value and the analytic gradient of the trilinear
// interpolant from the 8 grid samples around p, found through the dense brick index.
//
// It is the oracle of the OpenCL samplers, so it is written the way an OpenCL C 1.2 kernel reads:
// float and int arithmetic only, the constants of template_layout.h, flat arrays and no library
// calls; the cell's arithmetic is the one they share (kernels/cell_trilinear.h).
//
// Corners are numbered c = i + 2 j + 4 k for the offsets (i, j, k) in {0, 1}^3. A cell whose
// lower corner has all three voxel coordinates below MPU_BRICK_DIM - 1 lies inside one brick
// (3^3 / 4^3 = 42% of the cells): one index lookup and fixed code offsets serve all 8 corners
// (measured with 8^3 bricks on a 2-core EPYC VM: 49-53 ns a sample, 64-67 ns through the general
// path alone). An invalid code (MPU_CODE_INVALID) at any corner makes the sample invalid.
#include "bake/bake.hpp"

#include "cell_trilinear.h"

namespace mpuface {
namespace {

inline int brick_voxel(int x, int y, int z) {
  return x + MPU_BRICK_DIM * (y + MPU_BRICK_DIM * z);
}

}  // namespace

TemplateSample sample(const TemplateGrid& grid, const Eigen::Vector3f& p) {
  TemplateSample out;
  out.value = grid.band_mm;
  const std::int32_t* index = grid.brick_index.data();
  const std::int8_t* codes = grid.codes.data();
  const int nx = grid.bricks[0];
  const int ny = grid.bricks[1];
  const int nz = grid.bricks[2];
  const float inv_h = 1.0f / grid.voxel_mm;

  // Grid coordinates; the cell [g, g + 1] must lie inside the grid (NaN fails too).
  const float ux = (p.x() - grid.origin.x()) * inv_h;
  const float uy = (p.y() - grid.origin.y()) * inv_h;
  const float uz = (p.z() - grid.origin.z()) * inv_h;
  if (!(ux >= 0.0f && ux < (float)(nx * MPU_BRICK_DIM - 1))) return out;
  if (!(uy >= 0.0f && uy < (float)(ny * MPU_BRICK_DIM - 1))) return out;
  if (!(uz >= 0.0f && uz < (float)(nz * MPU_BRICK_DIM - 1))) return out;
  // u >= 0 here, so truncation is floor (convert_int() in OpenCL C); 13% faster than floor().
  const int gx = (int)ux;
  const int gy = (int)uy;
  const int gz = (int)uz;
  const float tx = ux - (float)gx;
  const float ty = uy - (float)gy;
  const float tz = uz - (float)gz;
  const int vx = gx & (MPU_BRICK_DIM - 1);
  const int vy = gy & (MPU_BRICK_DIM - 1);
  const int vz = gz & (MPU_BRICK_DIM - 1);

  float c[8];
  int all_valid = 1;
  if (vx < MPU_BRICK_DIM - 1 && vy < MPU_BRICK_DIM - 1 && vz < MPU_BRICK_DIM - 1) {
    // Fast path: all 8 corners in one brick.
    const int brick =
        index[(gx >> MPU_BRICK_LOG2) + nx * ((gy >> MPU_BRICK_LOG2) + ny * (gz >> MPU_BRICK_LOG2))];
    if (brick < 0) return out;
    const int v0 = brick_voxel(vx, vy, vz);
    const std::int8_t* base = codes + brick * MPU_BRICK_VOXELS + v0;
    for (int corner = 0; corner < 8; ++corner) {
      const int offset =
          (corner & 1) + MPU_BRICK_DIM * (((corner >> 1) & 1) + MPU_BRICK_DIM * (corner >> 2));
      all_valid &= base[offset] != MPU_CODE_INVALID;
      c[corner] = (float)base[offset];
    }
  } else {
    // General path: each corner through the index (corners may lie in neighbouring bricks).
    for (int corner = 0; corner < 8; ++corner) {
      const int cx = gx + (corner & 1);
      const int cy = gy + ((corner >> 1) & 1);
      const int cz = gz + (corner >> 2);
      const int brick = index[(cx >> MPU_BRICK_LOG2) +
                              nx * ((cy >> MPU_BRICK_LOG2) + ny * (cz >> MPU_BRICK_LOG2))];
      if (brick < 0) return out;
      const int v =
          brick_voxel(cx & (MPU_BRICK_DIM - 1), cy & (MPU_BRICK_DIM - 1), cz & (MPU_BRICK_DIM - 1));
      const std::int8_t code = codes[brick * MPU_BRICK_VOXELS + v];
      all_valid &= code != MPU_CODE_INVALID;
      c[corner] = (float)code;
    }
  }

  const float scale = grid.scale_mm;
  const float gscale = scale * inv_h;
  MPU_CELL_TRILINEAR(float, c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], tx, ty, tz, scale,
                     gscale, out.value, out.gradient.x(), out.gradient.y(), out.gradient.z());
  out.valid = all_valid != 0;
  return out;
}

}  // namespace mpuface
