// Prelude shared by every kernel, the one place of every -D option's default. The host passes
// -D options from device queries (device_build_options in host/cl/runtime.cpp) and from the
// matcher's tuning; these are the values when an option is absent.
#ifndef MPU_CONFIG_H
#define MPU_CONFIG_H

/* Helper functions are `static inline` (OpenCL C 1.2): a plain C99 `inline` definition gives no
 * external definition, and a compiler that chooses not to inline a call would fail to link. */
#define MPU_INLINE static inline

#ifndef MPU_DEVICE_IS_GPU
#define MPU_DEVICE_IS_GPU 0 /* from the device's type (device_build_options) */
#endif

/* icp_batch.cl (host/match/adaptive_ocl_batch.cpp passes all three): work-items a pair, points a
 * work-item samples at once (1, or 4, 8, 16 vector lanes), lane groups in flight. */
#ifndef MPU_ICP_WG
#define MPU_ICP_WG 64
#endif
#ifndef MPU_LANES
#define MPU_LANES 1
#endif
#ifndef MPU_BLOCKS
#define MPU_BLOCKS 1
#endif

#endif
