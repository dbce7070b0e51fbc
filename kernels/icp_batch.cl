// The whole adaptive ICP loop of many (probe, template) pairs in one launch: one work-group a
// pair, MPU_ICP_WG work-items striding over the probe's points. It computes the loop of
// host/registration/icp.cpp (run_icp) with the correspondence of host/match/adaptive_cpu.cpp, in
// float:
//   - per iteration k: p = R x + t, f and grad f from the template (apron_sample.h),
//     n = grad f / |grad f| or the rotated probe normal, y = p - f n (Hu & Liu 2013 Sect. 2.3
//     eq. 6), rejection of invalid samples and of |f| > T_k (Ben Amor et al. 2006 Sect. 3);
//   - the point-to-plane normal equations J^T J, J^T r with J = [p x n, n] and r = (p - y).n = f,
//     summed in a fixed order (lanes, then a fixed tree over the group in __local memory), so
//     the result does not depend on scheduling;
//   - one work-item solves the 6x6 (icp_solve.h), composes the Rodrigues step on the left,
//     re-orthonormalises and decides to stop; the pose and the decision reach the group through
//     __local memory, so every work-item takes the same branches (uniform control flow), and a
//     converged pair's group stops iterating;
//   - a final pass at tolerance_end: inliers, sum d^2, sum |d| and the deviation histogram
//     (Ben Amor Sect. 4).
// MPU_LANES = 1: a work-item samples one point at a time (GPUs); 4, 8 or 16: MPU_LANES
// consecutive points at once in vector types (CPU SIMD; MPU_BLOCKS lane groups in flight). Probe
// points and normals are planes of floats: x, y, z, nx, ny, nz and the point's weight w (the
// host's HeightWeighting), each `plane` long (padded by 64 past the last probe). Output record
// per pair: MPU_ICP_RECORD words (pose, iterations, converged, inliers, sum d^2, sum |d|, sum w,
// sum w d^2: the MPU_REC_* indices of mpu_abi.h), then `bins` histogram counts.
#include "mpu_config.h"  // first: the -D defaults (MPU_ICP_WG, MPU_LANES, MPU_BLOCKS)

#include "apron_sample.h"
#include "icp_solve.h"

// Sums red[t * WG + lid] over the group for terms t < terms, and cnt[lid], into index 0. The
// tree has a fixed shape, so the rounding is the same on every run.
MPU_INLINE void mpu_group_sum(__local float* red, __local uint* cnt, const int terms,
                              const int lid) {
  for (int s = MPU_ICP_WG / 2; s > 0; s >>= 1) {
    if (lid < s) {
      for (int t = 0; t < terms; ++t) red[t * MPU_ICP_WG + lid] += red[t * MPU_ICP_WG + lid + s];
      cnt[lid] += cnt[lid + s];
    }
    barrier(CLK_LOCAL_MEM_FENCE);
  }
}

typedef struct {
  MpuGrid grid;
  __global const int* index;
  __global const char* apron;
  __global const float* x; /* the probe's planes, offset to its first point */
  __global const float* y;
  __global const float* z;
  __global const float* nx;
  __global const float* ny;
  __global const float* nz;
  __global const float* w; /* the points' weights */
  int n;
  int probe_normal;
  int weight_alignment; /* 1: J and r scaled by sqrt(w) in the normal equations */
} MpuPair;

#include "icp_passes.h"

__kernel __attribute__((reqd_work_group_size(MPU_ICP_WG, 1, 1))) void icp_batch(
    __global const MpuArenaHeader* headers, __global const float* inv_h,
    __global const int* brick_index, __global const char* apron, __global const float* probe,
    __global const uint2* probe_ranges, __global const int2* pair_ids,
    __global const float* pair_initial,  // 12 per pair: R row-major, then t
    __global const float* tolerances,    // T_k per iteration (mm)
    const MpuIcpParams prm,              // the scalar parameters (mpu_abi.h)
    __global uint* out, __local uint* hist) {
  const uint plane = prm.plane;
  const int max_iterations = prm.max_iterations;
  const int schedule_iterations = prm.schedule_iterations;
  const float min_translation = prm.min_translation;
  const float min_rotation = prm.min_rotation;
  const uint min_inliers = prm.min_inliers;
  const int probe_normal = prm.probe_normal;
  const float tolerance_end = prm.tolerance_end;
  const int bins = prm.bins;
  const float per_bin = prm.per_bin;
  __local float red[MPU_ICP_TERMS * MPU_ICP_WG];
  __local uint cnt[MPU_ICP_WG];
  __local float pose[12];
  __local int state[3];  // stop, iterations, converged

  const int pair = (int)get_group_id(0);
  const int lid = (int)get_local_id(0);
  const int2 ids = pair_ids[pair];
  const uint2 range = probe_ranges[ids.x];
  __global const MpuArenaHeader* h = headers + ids.y;
  MpuPair pr;
  pr.grid = mpu_grid(h, inv_h[ids.y]);
  pr.index = brick_index + h->index_offset;
  pr.apron = apron + (ulong)h->brick_offset * MPU_APRON_STRIDE;
  pr.x = probe + range.x;
  pr.y = pr.x + plane;
  pr.z = pr.y + plane;
  pr.nx = pr.z + plane;
  pr.ny = pr.nx + plane;
  pr.nz = pr.ny + plane;
  pr.w = pr.nz + plane;
  pr.n = (int)range.y;
  pr.probe_normal = probe_normal;
  pr.weight_alignment = 0;  // set per iteration below (run_icp: only once the schedule ends)

  for (int i = lid; i < 12; i += MPU_ICP_WG) pose[i] = pair_initial[pair * 12 + i];
  if (lid == 0) state[0] = 0, state[1] = 0, state[2] = 0;
  barrier(CLK_LOCAL_MEM_FENCE);

  for (int k = 0; k < max_iterations; ++k) {
    float m[12];
    for (int i = 0; i < 12; ++i) m[i] = pose[i];
    float acc[MPU_ICP_TERMS];
    // Weighted once the tolerance schedule has ended (run_icp's rule): uniform over the group.
    pr.weight_alignment = prm.weight_alignment && k + 1 >= schedule_iterations;
    cnt[lid] = mpu_normal_equations(&pr, m, tolerances[k], lid, acc);
    for (int t = 0; t < MPU_ICP_TERMS; ++t) red[t * MPU_ICP_WG + lid] = acc[t];
    barrier(CLK_LOCAL_MEM_FENCE);
    mpu_group_sum(red, cnt, MPU_ICP_TERMS, lid);
    if (lid == 0) {
      float sums[MPU_ICP_TERMS];
      for (int t = 0; t < MPU_ICP_TERMS; ++t) sums[t] = red[t * MPU_ICP_WG];
      // Fewer inliers than max(min_inliers, 1), or a step that is not finite: stop unmoved.
      float delta[6];
      if (cnt[0] < max(min_inliers, 1u) || !mpu_solve_step(sums, delta)) {
        state[0] = 1;
      } else {
        mpu_compose_step(delta, pose);  // left composition + re-orthonormalisation
        state[1] = k + 1;
        const float tn = sqrt(delta[3] * delta[3] + delta[4] * delta[4] + delta[5] * delta[5]);
        const float wn = sqrt(delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2]);
        if (k + 1 >= schedule_iterations && tn < min_translation && wn < min_rotation) {
          state[0] = 1;
          state[2] = 1;
        }
      }
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    if (state[0]) break;  // the same value for every work-item: uniform
  }

  // Statistics at the final pose with the final tolerance: Ben Amor's deviations.
  float m[12];
  for (int i = 0; i < 12; ++i) m[i] = pose[i];
  for (int b = lid; b < bins; b += MPU_ICP_WG) hist[b] = 0;
  barrier(CLK_LOCAL_MEM_FENCE);
  float sums[4];
  cnt[lid] = mpu_deviations(&pr, m, tolerance_end, lid, bins, per_bin, hist, sums);
  for (int t = 0; t < 4; ++t) red[t * MPU_ICP_WG + lid] = sums[t];
  barrier(CLK_LOCAL_MEM_FENCE);
  mpu_group_sum(red, cnt, 4, lid);

  __global uint* rec = out + (ulong)pair * (MPU_ICP_RECORD + bins);
  if (lid == 0) {
    for (int i = 0; i < 12; ++i) rec[MPU_REC_POSE + i] = as_uint(pose[i]);
    rec[MPU_REC_ITERATIONS] = (uint)state[1];
    rec[MPU_REC_CONVERGED] = (uint)state[2];
    rec[MPU_REC_INLIERS] = cnt[0];
    rec[MPU_REC_SUM_D2] = as_uint(red[0]);
    rec[MPU_REC_SUM_ABS] = as_uint(red[MPU_ICP_WG]);
    rec[MPU_REC_SUM_W] = as_uint(red[2 * MPU_ICP_WG]);
    rec[MPU_REC_SUM_WD2] = as_uint(red[3 * MPU_ICP_WG]);
  }
  for (int b = lid; b < bins; b += MPU_ICP_WG) rec[MPU_ICP_RECORD + b] = hist[b];
}
