/* The samplers the ICP kernel uses, on the aproned brick layout (template_apron.h): the cell
 * arithmetic of every sampler (cell_trilinear.h, shared with template_sample.h and
 * gallery/bake/sampler.cpp), so a valid sample is bit-identical to theirs and validity the same;
 * an invalid sample returns value = band and a zero gradient (the ICP never reads them).
 *   mpu_sample_apron: one point (GPUs: a work-item a point);
 *   mpu_sample_lanes: MPU_LANES points at once in OpenCL vector types (CPUs: the arithmetic in
 *     SIMD lanes, the 5 loads of each lane scalar), compiled when MPU_LANES is 4 or 8. */
#ifndef MPU_APRON_SAMPLE_H
#define MPU_APRON_SAMPLE_H

#include "template_apron.h"
#include "template_sample.h"

/* PoCL's LLVM keeps these large functions out of line, passing the lane structs through the
 * stack with a call per lane group; forcing them inline took the ICP pass from 19.8 to 18.3 ns
 * of CPU a point (8 lanes, PoCL 3.1, EPYC Zen 1). GPU compilers inline them anyway, and not
 * every GPU front end takes the attribute. */
#if MPU_DEVICE_IS_GPU
#define MPU_HOT static inline
#else
#define MPU_HOT static inline __attribute__((always_inline))
#endif

MPU_HOT MpuSample mpu_sample_apron(const MpuGrid* grid, __global const int* index,
                                   __global const char* apron, float px, float py, float pz) {
#pragma OPENCL FP_CONTRACT OFF
  MpuSample out;
  out.value = grid->band;
  out.gx = 0.0f;
  out.gy = 0.0f;
  out.gz = 0.0f;
  out.valid = 0;
  const float inv_h = grid->inv_h;
  const float ux = (px - grid->ox) * inv_h;
  const float uy = (py - grid->oy) * inv_h;
  const float uz = (pz - grid->oz) * inv_h;
  if (!(ux >= 0.0f && ux < (float)(grid->nx * MPU_BRICK_DIM - 1))) return out;
  if (!(uy >= 0.0f && uy < (float)(grid->ny * MPU_BRICK_DIM - 1))) return out;
  if (!(uz >= 0.0f && uz < (float)(grid->nz * MPU_BRICK_DIM - 1))) return out;
  const int gx = (int)ux;
  const int gy = (int)uy;
  const int gz = (int)uz;
  const int brick = index[(gx >> MPU_BRICK_LOG2) +
                          grid->nx * ((gy >> MPU_BRICK_LOG2) + grid->ny * (gz >> MPU_BRICK_LOG2))];
  if (brick < 0) return out;
  __global const char* p = apron + brick * MPU_APRON_STRIDE + (gx & (MPU_BRICK_DIM - 1)) +
                           MPU_APRON_ROW * (gy & (MPU_BRICK_DIM - 1)) +
                           MPU_APRON_SLICE * (gz & (MPU_BRICK_DIM - 1));
  const char2 a = vload2(0, p);
  const char2 b = vload2(0, p + MPU_APRON_ROW);
  const char2 c = vload2(0, p + MPU_APRON_SLICE);
  const char2 d = vload2(0, p + MPU_APRON_SLICE + MPU_APRON_ROW);
  if (any(a == (char2)(MPU_APRON_INVALID)) || any(b == (char2)(MPU_APRON_INVALID)) ||
      any(c == (char2)(MPU_APRON_INVALID)) || any(d == (char2)(MPU_APRON_INVALID)))
    return out;
  const float tx = ux - (float)gx;
  const float ty = uy - (float)gy;
  const float tz = uz - (float)gz;
  const float c0 = (float)a.x, c1 = (float)a.y, c2 = (float)b.x, c3 = (float)b.y;
  const float c4 = (float)c.x, c5 = (float)c.y, c6 = (float)d.x, c7 = (float)d.y;
  const float scale = grid->scale;
  const float gscale = scale * inv_h;
  MPU_CELL_TRILINEAR(float, c0, c1, c2, c3, c4, c5, c6, c7, tx, ty, tz, scale, gscale, out.value,
                     out.gx, out.gy, out.gz);
  out.valid = 1;
  return out;
}

#if defined(MPU_LANES) && (MPU_LANES == 4 || MPU_LANES == 8 || MPU_LANES == 16)
#if MPU_LANES == 16
typedef float16 mpu_f;
typedef int16 mpu_i;
typedef char16 mpu_c;
/* M(component suffix, lane number) for every lane. */
// clang-format off
#define MPU_FOR_LANES(M) \
  M(0, 0) M(1, 1) M(2, 2) M(3, 3) M(4, 4) M(5, 5) M(6, 6) M(7, 7) \
  M(8, 8) M(9, 9) M(a, 10) M(b, 11) M(c, 12) M(d, 13) M(e, 14) M(f, 15)
// clang-format on
#define MPU_CONVERT_F convert_float16
#define MPU_CONVERT_I convert_int16
#define MPU_VLOAD vload16
#define MPU_LANE_IDS ((mpu_i)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
#define MPU_HSUM(v) (MPU_HSUM8((v).lo) + MPU_HSUM8((v).hi))
#define MPU_HSUM8(v) \
  ((((v).s0 + (v).s1) + ((v).s2 + (v).s3)) + (((v).s4 + (v).s5) + ((v).s6 + (v).s7)))
#elif MPU_LANES == 8
typedef float8 mpu_f;
typedef int8 mpu_i;
typedef char8 mpu_c;
#define MPU_FOR_LANES(M) M(0, 0) M(1, 1) M(2, 2) M(3, 3) M(4, 4) M(5, 5) M(6, 6) M(7, 7)
#define MPU_CONVERT_F convert_float8
#define MPU_CONVERT_I convert_int8
#define MPU_VLOAD vload8
#define MPU_LANE_IDS ((mpu_i)(0, 1, 2, 3, 4, 5, 6, 7))
#define MPU_HSUM(v) \
  ((((v).s0 + (v).s1) + ((v).s2 + (v).s3)) + (((v).s4 + (v).s5) + ((v).s6 + (v).s7)))
#else
typedef float4 mpu_f;
typedef int4 mpu_i;
typedef char4 mpu_c;
#define MPU_FOR_LANES(M) M(0, 0) M(1, 1) M(2, 2) M(3, 3)
#define MPU_CONVERT_F convert_float4
#define MPU_CONVERT_I convert_int4
#define MPU_VLOAD vload4
#define MPU_LANE_IDS ((mpu_i)(0, 1, 2, 3))
#define MPU_HSUM(v) (((v).s0 + (v).s1) + ((v).s2 + (v).s3))
#endif

typedef struct {
  mpu_f value, gx, gy, gz;
  mpu_i valid; /* -1 where valid, 0 elsewhere */
} MpuSamples;

/* Where MPU_LANES points fall: the fractional grid coordinates and the offset of each lane's
 * cell in the aproned bricks (0 and in = 0 where the lane is out of the grid, in an empty brick
 * or not live). The samplers run in three steps (locate, gather, interpolate) so that the ICP
 * pass can issue the dependent loads of several lane groups before it waits for any. */
typedef struct {
  mpu_f tx, ty, tz;
  mpu_i at, in;
} MpuCells;

/* The 8 corner codes of each lane, corner c = i + 2 j + 4 k. */
typedef struct {
  mpu_c k0, k1, k2, k3, k4, k5, k6, k7;
} MpuCorners;

MPU_HOT MpuCells mpu_locate_lanes(const MpuGrid* grid, __global const int* index, mpu_f px,
                                  mpu_f py, mpu_f pz, mpu_i live) {
#pragma OPENCL FP_CONTRACT OFF
  const float inv_h = grid->inv_h;
  const mpu_f ux = (px - grid->ox) * inv_h;
  const mpu_f uy = (py - grid->oy) * inv_h;
  const mpu_f uz = (pz - grid->oz) * inv_h;
  mpu_i in = live & (ux >= 0.0f) & (ux < (float)(grid->nx * MPU_BRICK_DIM - 1)) & (uy >= 0.0f) &
             (uy < (float)(grid->ny * MPU_BRICK_DIM - 1)) & (uz >= 0.0f) &
             (uz < (float)(grid->nz * MPU_BRICK_DIM - 1));
  /* Lanes outside the grid (or NaN) sample cell 0 instead, then count as invalid. */
  const mpu_f sx = select((mpu_f)(0.0f), ux, in);
  const mpu_f sy = select((mpu_f)(0.0f), uy, in);
  const mpu_f sz = select((mpu_f)(0.0f), uz, in);
  const mpu_i gx = MPU_CONVERT_I(sx); /* round toward zero: floor, as u >= 0 */
  const mpu_i gy = MPU_CONVERT_I(sy);
  const mpu_i gz = MPU_CONVERT_I(sz);
  const mpu_i lin = (gx >> MPU_BRICK_LOG2) +
                    grid->nx * ((gy >> MPU_BRICK_LOG2) + grid->ny * (gz >> MPU_BRICK_LOG2));
  const mpu_i off = (gx & (MPU_BRICK_DIM - 1)) + MPU_APRON_ROW * (gy & (MPU_BRICK_DIM - 1)) +
                    MPU_APRON_SLICE * (gz & (MPU_BRICK_DIM - 1));
  mpu_i brick;
#define MPU_INDEX_LANE(l, i) brick.s##l = index[lin.s##l];
  MPU_FOR_LANES(MPU_INDEX_LANE)
#undef MPU_INDEX_LANE
  MpuCells c;
  c.in = in & (brick >= 0);
  c.at = select((mpu_i)(0), brick * MPU_APRON_STRIDE + off, c.in);
  c.tx = sx - MPU_CONVERT_F(gx);
  c.ty = sy - MPU_CONVERT_F(gy);
  c.tz = sz - MPU_CONVERT_F(gz);
  return c;
}

MPU_HOT MpuCorners mpu_gather_lanes(__global const char* apron, const mpu_i at) {
  MpuCorners k;
#define MPU_CODES_LANE(l, i)                                            \
  {                                                                     \
    __global const char* p = apron + at.s##l;                           \
    const char2 a = vload2(0, p);                                       \
    const char2 b = vload2(0, p + MPU_APRON_ROW);                       \
    const char2 c = vload2(0, p + MPU_APRON_SLICE);                     \
    const char2 d = vload2(0, p + MPU_APRON_SLICE + MPU_APRON_ROW);     \
    k.k0.s##l = a.x, k.k1.s##l = a.y, k.k2.s##l = b.x, k.k3.s##l = b.y; \
    k.k4.s##l = c.x, k.k5.s##l = c.y, k.k6.s##l = d.x, k.k7.s##l = d.y; \
  }
  MPU_FOR_LANES(MPU_CODES_LANE)
#undef MPU_CODES_LANE
  return k;
}

/* Value and gradient: the shared cell arithmetic, in vector lanes. */
MPU_HOT MpuSamples mpu_interpolate_lanes(const MpuGrid* grid, const MpuCells* cell,
                                         const MpuCorners* k) {
#pragma OPENCL FP_CONTRACT OFF
  const mpu_c bad = (k->k0 == (mpu_c)(MPU_APRON_INVALID)) | (k->k1 == (mpu_c)(MPU_APRON_INVALID)) |
                    (k->k2 == (mpu_c)(MPU_APRON_INVALID)) | (k->k3 == (mpu_c)(MPU_APRON_INVALID)) |
                    (k->k4 == (mpu_c)(MPU_APRON_INVALID)) | (k->k5 == (mpu_c)(MPU_APRON_INVALID)) |
                    (k->k6 == (mpu_c)(MPU_APRON_INVALID)) | (k->k7 == (mpu_c)(MPU_APRON_INVALID));
  const mpu_i in = cell->in & ~MPU_CONVERT_I(bad);
  const mpu_f tx = cell->tx, ty = cell->ty, tz = cell->tz;
  const mpu_f c0 = MPU_CONVERT_F(k->k0), c1 = MPU_CONVERT_F(k->k1), c2 = MPU_CONVERT_F(k->k2);
  const mpu_f c3 = MPU_CONVERT_F(k->k3), c4 = MPU_CONVERT_F(k->k4), c5 = MPU_CONVERT_F(k->k5);
  const mpu_f c6 = MPU_CONVERT_F(k->k6), c7 = MPU_CONVERT_F(k->k7);
  const float scale = grid->scale;
  const float gscale = scale * grid->inv_h;
  mpu_f value, gx, gy, gz;
  MPU_CELL_TRILINEAR(mpu_f, c0, c1, c2, c3, c4, c5, c6, c7, tx, ty, tz, scale, gscale, value, gx,
                     gy, gz);
  MpuSamples out;
  out.valid = in;
  out.value = select((mpu_f)(grid->band), value, in);
  out.gx = select((mpu_f)(0.0f), gx, in);
  out.gy = select((mpu_f)(0.0f), gy, in);
  out.gz = select((mpu_f)(0.0f), gz, in);
  return out;
}

/* MPU_LANES points; lanes where `live` is 0 come back invalid. Per lane: one index load and 4
 * two-byte code loads at fixed offsets; the rest is vector arithmetic. */
MPU_HOT MpuSamples mpu_sample_lanes(const MpuGrid* grid, __global const int* index,
                                    __global const char* apron, mpu_f px, mpu_f py, mpu_f pz,
                                    mpu_i live) {
  const MpuCells cell = mpu_locate_lanes(grid, index, px, py, pz, live);
  const MpuCorners k = mpu_gather_lanes(apron, cell.at);
  return mpu_interpolate_lanes(grid, &cell, &k);
}
#endif

#endif
