/* The trilinear value and the analytic gradient of the trilinear interpolant in one grid cell,
 * written once for the C++ sampler (gallery/bake/sampler.cpp, the oracle) and the OpenCL
 * samplers (template_sample.h, apron_sample.h): valid C++ and OpenCL C 1.2, and for OpenCL vector
 * types, so that every sampler runs the same float operations in the same order (the callers
 * turn contraction into fma off). T is the float type (float, or floatN for N lanes at once);
 * c0..c7 the corner codes as T, corner c = i + 2 j + 4 k for the offsets (i, j, k) in {0, 1}^3;
 * tx, ty, tz the position in the cell in [0, 1); scale the code's millimetres and gscale =
 * scale / voxel. Assigns the value (mm) and the gradient (mm per mm) to VALUE, GX, GY, GZ. */
#ifndef MPU_CELL_TRILINEAR_H
#define MPU_CELL_TRILINEAR_H

/* clang-format off */
#define MPU_CELL_TRILINEAR(T, c0, c1, c2, c3, c4, c5, c6, c7, tx, ty, tz, scale, gscale, \
                           VALUE, GX, GY, GZ)                                           \
  do {                                                                                  \
    /* Interpolation (in code units) along x, then y, then z. */                       \
    const T mpu_x00 = (c0) + (tx) * ((c1) - (c0));                                      \
    const T mpu_x10 = (c2) + (tx) * ((c3) - (c2));                                      \
    const T mpu_x01 = (c4) + (tx) * ((c5) - (c4));                                      \
    const T mpu_x11 = (c6) + (tx) * ((c7) - (c6));                                      \
    const T mpu_y0 = mpu_x00 + (ty) * (mpu_x10 - mpu_x00);                              \
    const T mpu_y1 = mpu_x01 + (ty) * (mpu_x11 - mpu_x01);                              \
    /* Its partial derivatives with respect to tx, ty, tz. */                          \
    const T mpu_d00 = (c1) - (c0);                                                      \
    const T mpu_d10 = (c3) - (c2);                                                      \
    const T mpu_d01 = (c5) - (c4);                                                      \
    const T mpu_d11 = (c7) - (c6);                                                      \
    const T mpu_e0 = mpu_d00 + (ty) * (mpu_d10 - mpu_d00);                              \
    const T mpu_e1 = mpu_d01 + (ty) * (mpu_d11 - mpu_d01);                              \
    const T mpu_dy0 = mpu_x10 - mpu_x00;                                                \
    const T mpu_dy1 = mpu_x11 - mpu_x01;                                                \
    (VALUE) = (mpu_y0 + (tz) * (mpu_y1 - mpu_y0)) * (scale);                            \
    (GX) = (mpu_e0 + (tz) * (mpu_e1 - mpu_e0)) * (gscale);                              \
    (GY) = (mpu_dy0 + (tz) * (mpu_dy1 - mpu_dy0)) * (gscale);                           \
    (GZ) = (mpu_y1 - mpu_y0) * (gscale);                                                \
  } while (0)
/* clang-format on */

#endif
