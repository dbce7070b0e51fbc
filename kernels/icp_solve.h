/* The per-iteration work of one work-item in icp_batch.cl: the 6x6 point-to-plane solve and the
 * pose update, in float, mirroring solve_step, step_motion and the re-orthonormalisation of
 * host/registration/icp.cpp (which does them in double with Eigen). */
#ifndef MPU_ICP_SOLVE_H
#define MPU_ICP_SOLVE_H

#include "mpu_config.h" /* MPU_INLINE */

/* Solves (J^T J + lambda I) delta = -J^T r from sums[0..20] (the upper triangle of J^T J, row by
 * row) and sums[21..26] (J^T r), lambda = 1e-9 trace / 6 + 1e-12 as on the host. In float the
 * system is first scaled to a unit diagonal (rotations in mm^2 and translations in 1 differ by
 * ~1e5 on a face), then factored LDL^T with symmetric pivoting on the largest remaining
 * diagonal. Where the data leave a motion unobservable, J^T J is singular and the host's ridge
 * sets that part of the step to ~0; in float the ridge is below the rounding of the Schur
 * complements, so a pivot that rounding alone could have produced (<= 64 eps of the scaled unit
 * diagonal) is treated as zero and its component of the step set to 0, the same effect.
 * Returns 0 if the step is not finite. */
MPU_INLINE int mpu_solve_step(const float* sums, float* delta) {
  float a[36];
  int t = 0;
  for (int u = 0; u < 6; ++u) {
    for (int v = u; v < 6; ++v) {
      a[u * 6 + v] = sums[t];
      a[v * 6 + u] = sums[t];
      ++t;
    }
  }
  float trace = 0.0f;
  for (int u = 0; u < 6; ++u) trace += a[u * 7];
  const float lambda = 1e-9f * trace / 6.0f + 1e-12f;
  float sc[6]; /* Jacobi scaling: a <- S a S, S = diag(1 / sqrt(a_uu)) */
  for (int u = 0; u < 6; ++u) {
    a[u * 7] += lambda;
    sc[u] = a[u * 7] > 0.0f ? 1.0f / sqrt(a[u * 7]) : 0.0f;
  }
  for (int u = 0; u < 6; ++u) {
    for (int v = 0; v < 6; ++v) a[u * 6 + v] *= sc[u] * sc[v];
  }
  const float cutoff = 64.0f * FLT_EPSILON;

  int perm[6];
  float d[6];
  for (int u = 0; u < 6; ++u) perm[u] = u;
  for (int k = 0; k < 6; ++k) {
    int p = k;
    for (int i = k + 1; i < 6; ++i) {
      if (a[i * 7] > a[p * 7]) p = i;
    }
    if (p != k) { /* symmetric swap of rows and columns k and p */
      for (int j = 0; j < 6; ++j) {
        const float r = a[k * 6 + j];
        a[k * 6 + j] = a[p * 6 + j];
        a[p * 6 + j] = r;
      }
      for (int i = 0; i < 6; ++i) {
        const float c = a[i * 6 + k];
        a[i * 6 + k] = a[i * 6 + p];
        a[i * 6 + p] = c;
      }
      const int q = perm[k];
      perm[k] = perm[p];
      perm[p] = q;
    }
    d[k] = a[k * 7] > cutoff ? a[k * 7] : 0.0f;
    for (int i = k + 1; i < 6; ++i) {
      const float l = d[k] != 0.0f ? a[i * 6 + k] / d[k] : 0.0f;
      for (int j = k + 1; j <= i; ++j) a[i * 6 + j] -= l * a[k * 6 + j];
      a[i * 6 + k] = l; /* L below the diagonal */
    }
    for (int i = k + 1; i < 6; ++i) {
      /* keep the trailing block symmetric */
      for (int j = i + 1; j < 6; ++j) a[i * 6 + j] = a[j * 6 + i];
    }
  }

  float y[6];
  for (int i = 0; i < 6; ++i) {
    float s = -sums[21 + perm[i]] * sc[perm[i]];
    for (int j = 0; j < i; ++j) s -= a[i * 6 + j] * y[j];
    y[i] = s;
  }
  for (int i = 0; i < 6; ++i) y[i] = d[i] != 0.0f ? y[i] / d[i] : 0.0f;
  for (int i = 5; i >= 0; --i) {
    float s = y[i];
    for (int j = i + 1; j < 6; ++j) s -= a[j * 6 + i] * y[j];
    y[i] = s;
  }
  int finite = 1;
  for (int i = 0; i < 6; ++i) {
    delta[perm[i]] = y[i] * sc[perm[i]];
    finite &= isfinite(y[i]) ? 1 : 0;
  }
  return finite;
}

/* pose = step(delta) * pose, then R re-orthonormalised through a normalised quaternion (as the
 * host does with Eigen::Quaterniond(R).normalized()). step(delta): rotation by the angle |w|
 * about w / |w| (Rodrigues, Eigen's AngleAxis::toRotationMatrix), then translation by t. pose:
 * R row-major in [0..8], t in [9..11]. */
MPU_INLINE void mpu_compose_step(const float* delta, __local float* pose) {
  float s[9] = {1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f};
  const float angle = sqrt(delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2]);
  if (angle > 0.0f) {
    const float ax = delta[0] / angle, ay = delta[1] / angle, az = delta[2] / angle;
    const float sn = sin(angle), c = cos(angle), c1 = 1.0f - c;
    s[0] = c1 * ax * ax + c;
    s[4] = c1 * ay * ay + c;
    s[8] = c1 * az * az + c;
    s[1] = c1 * ax * ay - sn * az;
    s[3] = c1 * ax * ay + sn * az;
    s[2] = c1 * ax * az + sn * ay;
    s[6] = c1 * ax * az - sn * ay;
    s[5] = c1 * ay * az - sn * ax;
    s[7] = c1 * ay * az + sn * ax;
  }
  float r[9], tr[3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      r[i * 3 + j] = s[i * 3] * pose[j] + s[i * 3 + 1] * pose[3 + j] + s[i * 3 + 2] * pose[6 + j];
    }
    tr[i] = s[i * 3] * pose[9] + s[i * 3 + 1] * pose[10] + s[i * 3 + 2] * pose[11] + delta[3 + i];
  }

  /* Quaternion of r (Shepperd's method, as Eigen), normalised, back to a matrix. */
  float q[4]; /* x, y, z, w */
  const float trace = r[0] + r[4] + r[8];
  if (trace > 0.0f) {
    float t = sqrt(trace + 1.0f);
    q[3] = 0.5f * t;
    t = 0.5f / t;
    q[0] = (r[7] - r[5]) * t;
    q[1] = (r[2] - r[6]) * t;
    q[2] = (r[3] - r[1]) * t;
  } else {
    int i = 0;
    if (r[4] > r[0]) i = 1;
    if (r[8] > r[i * 4]) i = 2;
    const int j = (i + 1) % 3;
    const int k = (j + 1) % 3;
    float t = sqrt(r[i * 4] - r[j * 4] - r[k * 4] + 1.0f);
    q[i] = 0.5f * t;
    t = 0.5f / t;
    q[3] = (r[k * 3 + j] - r[j * 3 + k]) * t;
    q[j] = (r[j * 3 + i] + r[i * 3 + j]) * t;
    q[k] = (r[k * 3 + i] + r[i * 3 + k]) * t;
  }
  const float qn = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; ++i) q[i] /= qn;
  const float tx = 2.0f * q[0], ty = 2.0f * q[1], tz = 2.0f * q[2];
  const float twx = tx * q[3], twy = ty * q[3], twz = tz * q[3];
  const float txx = tx * q[0], txy = ty * q[0], txz = tz * q[0];
  const float tyy = ty * q[1], tyz = tz * q[1], tzz = tz * q[2];
  pose[0] = 1.0f - (tyy + tzz);
  pose[1] = txy - twz;
  pose[2] = txz + twy;
  pose[3] = txy + twz;
  pose[4] = 1.0f - (txx + tzz);
  pose[5] = tyz - twx;
  pose[6] = txz - twy;
  pose[7] = tyz + twx;
  pose[8] = 1.0f - (txx + tyy);
  for (int i = 0; i < 3; ++i) pose[9 + i] = tr[i];
}

#endif
