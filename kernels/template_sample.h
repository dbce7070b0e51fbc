/* The OpenCL C template sampler: trilinear value and the analytic gradient of the trilinear
 * interpolant from the 8 grid samples around p, found through the dense brick index of one
 * template of the arena (gallery/bake/arena.hpp). It follows gallery/bake/sampler.cpp line for
 * line and shares its cell arithmetic (cell_trilinear.h; no contraction into fma), so that the
 * C++ sampler is its oracle: tests/match_adaptive_ocl_test.cpp compares the two on random points.
 *
 * Corners are numbered c = i + 2 j + 4 k for the offsets (i, j, k) in {0, 1}^3. */
#ifndef MPU_TEMPLATE_SAMPLE_H
#define MPU_TEMPLATE_SAMPLE_H

#include "cell_trilinear.h"
#include "mpu_abi.h"
#include "mpu_config.h" /* MPU_INLINE */
#include "template_layout.h"

/* One template as the sampler reads it: the header fields in private memory and the template's
 * slices of the arena arrays (pointers already offset). */
typedef struct {
  float ox, oy, oz;
  float inv_h; /* 1 / voxel_mm, computed on the host exactly as sampler.cpp does */
  float scale;
  float band;
  int nx, ny, nz;
} MpuGrid;

typedef struct {
  float value; /* signed distance, mm (truncated to the band) */
  float gx, gy, gz;
  int valid; /* all 8 corners allocated and valid */
} MpuSample;

MPU_INLINE MpuGrid mpu_grid(__global const MpuArenaHeader* h, float inv_h) {
  MpuGrid g;
  g.ox = h->origin[0];
  g.oy = h->origin[1];
  g.oz = h->origin[2];
  g.inv_h = inv_h;
  g.scale = h->scale_mm;
  g.band = h->band_mm;
  g.nx = h->bricks[0];
  g.ny = h->bricks[1];
  g.nz = h->bricks[2];
  return g;
}

MPU_INLINE int mpu_brick_voxel(int x, int y, int z) {
  return x + MPU_BRICK_DIM * (y + MPU_BRICK_DIM * z);
}

/* index: the template's brick index; codes: the arena's codes offset by the template's
 * brick_offset bricks, so brick ids stay local as in the C++ grid. */
MPU_INLINE MpuSample mpu_sample(const MpuGrid* grid, __global const int* index,
                                __global const char* codes, float px, float py, float pz) {
  /* The host sampler is compiled without fma; keep every a * b + c rounded twice here too. */
#pragma OPENCL FP_CONTRACT OFF
  MpuSample out;
  out.value = grid->band;
  out.gx = 0.0f;
  out.gy = 0.0f;
  out.gz = 0.0f;
  out.valid = 0;
  const int nx = grid->nx;
  const int ny = grid->ny;
  const int nz = grid->nz;
  const float inv_h = grid->inv_h;

  /* Grid coordinates; the cell [g, g + 1] must lie inside the grid (NaN fails too). */
  const float ux = (px - grid->ox) * inv_h;
  const float uy = (py - grid->oy) * inv_h;
  const float uz = (pz - grid->oz) * inv_h;
  if (!(ux >= 0.0f && ux < (float)(nx * MPU_BRICK_DIM - 1))) return out;
  if (!(uy >= 0.0f && uy < (float)(ny * MPU_BRICK_DIM - 1))) return out;
  if (!(uz >= 0.0f && uz < (float)(nz * MPU_BRICK_DIM - 1))) return out;
  /* u >= 0 here, so truncation is floor. */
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
    /* Fast path: all 8 corners in one brick. */
    const int brick =
        index[(gx >> MPU_BRICK_LOG2) + nx * ((gy >> MPU_BRICK_LOG2) + ny * (gz >> MPU_BRICK_LOG2))];
    if (brick < 0) return out;
    const int v0 = mpu_brick_voxel(vx, vy, vz);
    __global const char* base = codes + brick * MPU_BRICK_VOXELS + v0;
    for (int corner = 0; corner < 8; ++corner) {
      const int offset =
          (corner & 1) + MPU_BRICK_DIM * (((corner >> 1) & 1) + MPU_BRICK_DIM * (corner >> 2));
      all_valid &= base[offset] != MPU_CODE_INVALID;
      c[corner] = (float)base[offset];
    }
  } else {
    /* General path: each corner through the index (corners may lie in neighbouring bricks). */
    for (int corner = 0; corner < 8; ++corner) {
      const int cx = gx + (corner & 1);
      const int cy = gy + ((corner >> 1) & 1);
      const int cz = gz + (corner >> 2);
      const int brick = index[(cx >> MPU_BRICK_LOG2) +
                              nx * ((cy >> MPU_BRICK_LOG2) + ny * (cz >> MPU_BRICK_LOG2))];
      if (brick < 0) return out;
      const int v = mpu_brick_voxel(cx & (MPU_BRICK_DIM - 1), cy & (MPU_BRICK_DIM - 1),
                                    cz & (MPU_BRICK_DIM - 1));
      const char code = codes[brick * MPU_BRICK_VOXELS + v];
      all_valid &= code != MPU_CODE_INVALID;
      c[corner] = (float)code;
    }
  }

  const float scale = grid->scale;
  const float gscale = scale * inv_h;
  MPU_CELL_TRILINEAR(float, c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], tx, ty, tz, scale,
                     gscale, out.value, out.gx, out.gy, out.gz);
  out.valid = all_valid != 0;
  return out;
}

#endif
