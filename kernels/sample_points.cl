// Samples one template of the arena at many points, for the oracle tests of the OpenCL samplers
// against gallery/bake/sampler.cpp and for the ns-per-sample benchmark:
//   sample_points:        the mirror sampler on the plain 4^3 bricks (template_sample.h), a point a
//                         work-item;
//   sample_points_apron:  the ICP kernel's one-point sampler on the aproned bricks;
//   sample_points_lanes:  the ICP kernel's MPU_LANES-point sampler, MPU_LANES points a work-item.
// out: (value, gradient x, y, z) per point; out_valid: 1 where all 8 corners are valid.
#include "mpu_config.h"  // first: the -D defaults; the host builds this file with MPU_LANES=16

#include "apron_sample.h"

__kernel void sample_points(__global const MpuArenaHeader* headers, __global const float* inv_h,
                            __global const int* brick_index, __global const char* codes,
                            const uint item, __global const float4* points, const uint count,
                            __global float4* out, __global int* out_valid) {
  const uint i = get_global_id(0);
  if (i >= count) return;
  __global const MpuArenaHeader* h = headers + item;
  const MpuGrid grid = mpu_grid(h, inv_h[item]);
  const float4 p = points[i];
  const MpuSample s = mpu_sample(&grid, brick_index + h->index_offset,
                                 codes + (ulong)h->brick_offset * MPU_BRICK_VOXELS, p.x, p.y, p.z);
  out[i] = (float4)(s.value, s.gx, s.gy, s.gz);
  out_valid[i] = s.valid;
}

__kernel void sample_points_apron(__global const MpuArenaHeader* headers,
                                  __global const float* inv_h, __global const int* brick_index,
                                  __global const char* apron, const uint item,
                                  __global const float4* points, const uint count,
                                  __global float4* out, __global int* out_valid) {
  const uint i = get_global_id(0);
  if (i >= count) return;
  __global const MpuArenaHeader* h = headers + item;
  const MpuGrid grid = mpu_grid(h, inv_h[item]);
  const float4 p = points[i];
  const MpuSample s =
      mpu_sample_apron(&grid, brick_index + h->index_offset,
                       apron + (ulong)h->brick_offset * MPU_APRON_STRIDE, p.x, p.y, p.z);
  out[i] = (float4)(s.value, s.gx, s.gy, s.gz);
  out_valid[i] = s.valid;
}

__kernel void sample_points_lanes(__global const MpuArenaHeader* headers,
                                  __global const float* inv_h, __global const int* brick_index,
                                  __global const char* apron, const uint item,
                                  __global const float4* points, const uint count,
                                  __global float4* out, __global int* out_valid) {
  const int base = (int)get_global_id(0) * MPU_LANES;
  if (base >= (int)count) return;
  __global const MpuArenaHeader* h = headers + item;
  const MpuGrid grid = mpu_grid(h, inv_h[item]);
  mpu_f px, py, pz;
  const mpu_i live = (MPU_LANE_IDS + base) < (int)count;
#define MPU_LOAD_LANE(l, i)                                 \
  {                                                         \
    const float4 p = points[min(base + i, (int)count - 1)]; \
    px.s##l = p.x, py.s##l = p.y, pz.s##l = p.z;            \
  }
  MPU_FOR_LANES(MPU_LOAD_LANE)
  const MpuSamples s =
      mpu_sample_lanes(&grid, brick_index + h->index_offset,
                       apron + (ulong)h->brick_offset * MPU_APRON_STRIDE, px, py, pz, live);
#define MPU_STORE_LANE(l, i)                                                 \
  if (live.s##l) {                                                           \
    out[base + i] = (float4)(s.value.s##l, s.gx.s##l, s.gy.s##l, s.gz.s##l); \
    out_valid[base + i] = s.valid.s##l ? 1 : 0;                              \
  }
  MPU_FOR_LANES(MPU_STORE_LANE)
}
