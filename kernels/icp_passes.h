/* The two passes of icp_batch.cl over one work-item's share of a probe, at pose m (R row-major,
 * then t): the point-to-plane normal equations of an ICP step at tolerance `tol`, and the
 * deviation statistics of the final pose (with the weighted sums sum w, sum w d^2 of the
 * score). With pr->weight_alignment, J and r are scaled by sqrt(w) (weighted least squares).
 * Each returns the work-item's inlier count; its sums are in a fixed order (points in order,
 * then lanes pairwise), so runs repeat bit for bit.
 * The correspondence is adaptive_cpu.cpp's: a valid sample, n = grad f / |grad f| (or the rotated
 * probe normal) with |n| > 1e-6, r = f, and |f| <= T (Ben Amor's tolerance rejection). */
#ifndef MPU_ICP_PASSES_H
#define MPU_ICP_PASSES_H

#if MPU_LANES == 1

/* One point: returns 1 with the unit normal and f when it is an inlier at tolerance tol. */
MPU_HOT int mpu_inlier(const MpuPair* pr, const float* m, const float tol, const int i, float* p,
                       float* n, float* f) {
  const float x = pr->x[i], y = pr->y[i], z = pr->z[i];
  p[0] = m[0] * x + m[1] * y + m[2] * z + m[9];
  p[1] = m[3] * x + m[4] * y + m[5] * z + m[10];
  p[2] = m[6] * x + m[7] * y + m[8] * z + m[11];
  const MpuSample s = mpu_sample_apron(&pr->grid, pr->index, pr->apron, p[0], p[1], p[2]);
  if (!s.valid) return 0;  // outside the band, or a hole of the template
  float mx = s.gx, my = s.gy, mz = s.gz;
  if (pr->probe_normal) {
    const float qx = pr->nx[i], qy = pr->ny[i], qz = pr->nz[i];
    mx = m[0] * qx + m[1] * qy + m[2] * qz;
    my = m[3] * qx + m[4] * qy + m[5] * qz;
    mz = m[6] * qx + m[7] * qy + m[8] * qz;
  }
  const float len = sqrt(mx * mx + my * my + mz * mz);
  if (!(len > 1e-6f)) return 0;  // a flat (saturated) field or a probe without normals
  n[0] = mx / len;
  n[1] = my / len;
  n[2] = mz / len;
  *f = s.value;
  return fabs(s.value) <= tol;  // Ben Amor: reject |d| > T (and NaN)
}

MPU_HOT uint mpu_normal_equations(const MpuPair* pr, const float* m, const float tol, const int lid,
                                  float* acc) {
  for (int t = 0; t < MPU_ICP_TERMS; ++t) acc[t] = 0.0f;
  uint inliers = 0;
  for (int i = lid; i < pr->n; i += MPU_ICP_WG) {
    float p[3], n[3], f;
    if (!mpu_inlier(pr, m, tol, i, p, n, &f)) continue;
    // A small motion p -> p + w x p + t changes r = (p - y) . n = f by (p x n) . w + n . t:
    // J = [p x n, n], and the step solves J^T J delta = -J^T r.
    float j[6];
    j[0] = p[1] * n[2] - p[2] * n[1];
    j[1] = p[2] * n[0] - p[0] * n[2];
    j[2] = p[0] * n[1] - p[1] * n[0];
    j[3] = n[0];
    j[4] = n[1];
    j[5] = n[2];
    if (pr->weight_alignment) {
      const float sw = sqrt(pr->w[i]);
      for (int u = 0; u < 6; ++u) j[u] *= sw;
      f *= sw;
    }
    int t = 0;
    for (int u = 0; u < 6; ++u) {
      for (int v = u; v < 6; ++v) acc[t++] += j[u] * j[v];
    }
    for (int u = 0; u < 6; ++u) acc[21 + u] += j[u] * f;
    ++inliers;
  }
  return inliers;
}

MPU_HOT uint mpu_deviations(const MpuPair* pr, const float* m, const float tol, const int lid,
                            const int bins, const float per_bin, __local uint* hist, float* sums) {
  float sum_d2 = 0.0f, sum_abs = 0.0f, sum_w = 0.0f, sum_wd2 = 0.0f;
  uint inliers = 0;
  for (int i = lid; i < pr->n; i += MPU_ICP_WG) {
    float p[3], n[3], f;
    if (!mpu_inlier(pr, m, tol, i, p, n, &f)) continue;
    const float d = fabs(f);
    const float w = pr->w[i];
    ++inliers;
    sum_d2 += d * d;
    sum_abs += d;
    sum_w += w;
    sum_wd2 += w * d * d;
    atomic_inc(&hist[(int)fmin(d * per_bin, (float)(bins - 1))]);  // integer counts: order-free
  }
  sums[0] = sum_d2;
  sums[1] = sum_abs;
  sums[2] = sum_w;
  sums[3] = sum_wd2;
  return inliers;
}

#else /* MPU_LANES points at once */

/* The inlier mask of MPU_LANES consecutive points from `base`, with p, the unit normal and f;
 * rejected lanes get zero j terms through select (never 0 * NaN). */
typedef struct {
  mpu_f px, py, pz, nx, ny, nz, f;
  mpu_i ok;
} MpuLanes;

MPU_HOT MpuLanes mpu_transform_lanes(const MpuPair* pr, const float* m, const int base) {
  MpuLanes o;
  const mpu_f x = MPU_VLOAD(0, pr->x + base);
  const mpu_f y = MPU_VLOAD(0, pr->y + base);
  const mpu_f z = MPU_VLOAD(0, pr->z + base);
  o.px = m[0] * x + m[1] * y + m[2] * z + m[9];
  o.py = m[3] * x + m[4] * y + m[5] * z + m[10];
  o.pz = m[6] * x + m[7] * y + m[8] * z + m[11];
  o.ok = (MPU_LANE_IDS + base) < pr->n; /* live */
  return o;
}

/* The normal and the inlier test of transformed lanes `o` with their samples `s`. */
MPU_HOT void mpu_correspond_lanes(const MpuPair* pr, const float* m, const float tol,
                                  const int base, const MpuSamples* s, MpuLanes* o) {
  mpu_f mx = s->gx, my = s->gy, mz = s->gz;
  if (pr->probe_normal) {
    const mpu_f qx = MPU_VLOAD(0, pr->nx + base);
    const mpu_f qy = MPU_VLOAD(0, pr->ny + base);
    const mpu_f qz = MPU_VLOAD(0, pr->nz + base);
    mx = m[0] * qx + m[1] * qy + m[2] * qz;
    my = m[3] * qx + m[4] * qy + m[5] * qz;
    mz = m[6] * qx + m[7] * qy + m[8] * qz;
  }
  const mpu_f len = sqrt(mx * mx + my * my + mz * mz);
  o->ok = s->valid & (len > 1e-6f) & (fabs(s->value) <= tol);
  const mpu_f inv = 1.0f / len;
  o->nx = select((mpu_f)(0.0f), mx * inv, o->ok);
  o->ny = select((mpu_f)(0.0f), my * inv, o->ok);
  o->nz = select((mpu_f)(0.0f), mz * inv, o->ok);
  o->f = select((mpu_f)(0.0f), s->value, o->ok);
}

MPU_HOT MpuLanes mpu_inlier_lanes(const MpuPair* pr, const float* m, const float tol,
                                  const int base) {
  MpuLanes o = mpu_transform_lanes(pr, m, base);
  const MpuSamples s = mpu_sample_lanes(&pr->grid, pr->index, pr->apron, o.px, o.py, o.pz, o.ok);
  mpu_correspond_lanes(pr, m, tol, base, &s, &o);
  return o;
}

/* The 21 (t, u, v) of the upper triangle of J^T J, row by row (the order of the sums). */
// clang-format off
#define MPU_JTJ(M) \
  M(0, 0, 0) M(1, 0, 1) M(2, 0, 2) M(3, 0, 3) M(4, 0, 4) M(5, 0, 5) \
  M(6, 1, 1) M(7, 1, 2) M(8, 1, 3) M(9, 1, 4) M(10, 1, 5) \
  M(11, 2, 2) M(12, 2, 3) M(13, 2, 4) M(14, 2, 5) \
  M(15, 3, 3) M(16, 3, 4) M(17, 3, 5) \
  M(18, 4, 4) M(19, 4, 5) \
  M(20, 5, 5)
// clang-format on
#define MPU_JTR(M) M(21, 0) M(22, 1) M(23, 2) M(24, 3) M(25, 4) M(26, 5)

MPU_HOT uint mpu_normal_equations(const MpuPair* pr, const float* m, const float tol, const int lid,
                                  float* acc) {
/* The sums are kept 4 lanes wide: 27 accumulators of MPU_LANES floats do not fit the 16 vector
 * registers, and storing the spilled ones back for every 4 lanes cost more than folding the
 * products of all lanes into one float4 first (fixed order: quarter 0, 1, 2, 3). */
#if MPU_LANES == 16
#define MPU_FOLD(a, b) \
  ((a).s0123 * (b).s0123 + (a).s4567 * (b).s4567 + (a).s89ab * (b).s89ab + (a).scdef * (b).scdef)
#elif MPU_LANES == 8
#define MPU_FOLD(a, b) ((a).s0123 * (b).s0123 + (a).s4567 * (b).s4567)
#else
#define MPU_FOLD(a, b) ((a) * (b))
#endif
#define MPU_ZERO3(t, u, v) float4 a##t = (float4)(0.0f);
#define MPU_ZERO2(t, u) float4 a##t = (float4)(0.0f);
  MPU_JTJ(MPU_ZERO3)
  MPU_JTR(MPU_ZERO2)
  mpu_i count = (mpu_i)(0);
  // MPU_BLOCKS groups of lanes at a time, step by step (locate, gather, interpolate and
  // accumulate), so that the dependent index and code loads of one group can overlap the
  // others' (on PoCL / Zen 1 it measured no gain: the pass is bound by its µop count there).
  const int chunk = MPU_LANES * MPU_BLOCKS;
  for (int base = lid * chunk; base < pr->n; base += MPU_ICP_WG * chunk) {
    MpuLanes o[MPU_BLOCKS];
    MpuCells cell[MPU_BLOCKS];
    MpuCorners k[MPU_BLOCKS];
    for (int b = 0; b < MPU_BLOCKS; ++b) {
      o[b] = mpu_transform_lanes(pr, m, base + b * MPU_LANES);
      cell[b] = mpu_locate_lanes(&pr->grid, pr->index, o[b].px, o[b].py, o[b].pz, o[b].ok);
    }
    for (int b = 0; b < MPU_BLOCKS; ++b) k[b] = mpu_gather_lanes(pr->apron, cell[b].at);
    for (int b = 0; b < MPU_BLOCKS; ++b) {
      const MpuSamples s = mpu_interpolate_lanes(&pr->grid, &cell[b], &k[b]);
      mpu_correspond_lanes(pr, m, tol, base + b * MPU_LANES, &s, &o[b]);
      // J = [p x n, n] (see the one-point version), zero on rejected lanes.
      mpu_f j0 = select((mpu_f)(0.0f), o[b].py * o[b].nz - o[b].pz * o[b].ny, o[b].ok);
      mpu_f j1 = select((mpu_f)(0.0f), o[b].pz * o[b].nx - o[b].px * o[b].nz, o[b].ok);
      mpu_f j2 = select((mpu_f)(0.0f), o[b].px * o[b].ny - o[b].py * o[b].nx, o[b].ok);
      mpu_f j3 = o[b].nx, j4 = o[b].ny, j5 = o[b].nz;
      mpu_f f = o[b].f;
      if (pr->weight_alignment) {  // uniform across the group
        const mpu_f sw = sqrt(MPU_VLOAD(0, pr->w + base + b * MPU_LANES));
        j0 *= sw, j1 *= sw, j2 *= sw, j3 *= sw, j4 *= sw, j5 *= sw, f *= sw;
      }
#define MPU_ADD3(t, u, v) a##t += MPU_FOLD(j##u, j##v);
#define MPU_ADD2(t, u) a##t += MPU_FOLD(j##u, f);
      MPU_JTJ(MPU_ADD3)
      MPU_JTR(MPU_ADD2)
      count += o[b].ok & 1;
    }
  }
#define MPU_STORE3(t, u, v) acc[t] = (a##t.s0 + a##t.s1) + (a##t.s2 + a##t.s3);
#define MPU_STORE2(t, u) acc[t] = (a##t.s0 + a##t.s1) + (a##t.s2 + a##t.s3);
  MPU_JTJ(MPU_STORE3)
  MPU_JTR(MPU_STORE2)
  return (uint)MPU_HSUM(count);
}

MPU_HOT uint mpu_deviations(const MpuPair* pr, const float* m, const float tol, const int lid,
                            const int bins, const float per_bin, __local uint* hist, float* sums) {
  mpu_f sum_d2 = (mpu_f)(0.0f), sum_abs = (mpu_f)(0.0f);
  mpu_f sum_w = (mpu_f)(0.0f), sum_wd2 = (mpu_f)(0.0f);
  mpu_i count = (mpu_i)(0);
  for (int base = lid * MPU_LANES; base < pr->n; base += MPU_ICP_WG * MPU_LANES) {
    const MpuLanes o = mpu_inlier_lanes(pr, m, tol, base);
    const mpu_f d = fabs(o.f);  // 0 on rejected lanes
    const mpu_f w = select((mpu_f)(0.0f), MPU_VLOAD(0, pr->w + base), o.ok);
    sum_d2 += d * d;
    sum_abs += d;
    sum_w += w;
    sum_wd2 += w * d * d;
    count += o.ok & 1;
    const mpu_i bin = MPU_CONVERT_I(fmin(d * per_bin, (float)(bins - 1)));
#define MPU_HIST_LANE(l, i) \
  if (o.ok.s##l) atomic_inc(&hist[bin.s##l]);
    MPU_FOR_LANES(MPU_HIST_LANE)
#undef MPU_HIST_LANE
  }
  sums[0] = MPU_HSUM(sum_d2);
  sums[1] = MPU_HSUM(sum_abs);
  sums[2] = MPU_HSUM(sum_w);
  sums[3] = MPU_HSUM(sum_wd2);
  return (uint)MPU_HSUM(count);
}

#endif

#endif
