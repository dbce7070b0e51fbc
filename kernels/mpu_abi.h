/* What crosses between the host and the kernels, declared once for both: valid C++ and OpenCL C
 * 1.2. Every field is a 4-byte scalar, so that a C++ compiler and an OpenCL compiler lay the
 * structs out alike; the host checks their sizes and offsets with static_assert
 * (gallery/bake/arena.hpp, host/match/adaptive_ocl_batch.cpp). */
#ifndef MPU_ABI_H
#define MPU_ABI_H

#ifdef __OPENCL_VERSION__
typedef uint mpu_u32;
typedef int mpu_i32;
#else
#include <stdint.h>
typedef uint32_t mpu_u32;
typedef int32_t mpu_i32;
#endif

/* One template's header in the arena (mpuface::ArenaHeader, gallery/bake/arena.hpp): 48 bytes. */
typedef struct {
  float origin[3];
  float voxel_mm;
  mpu_i32 bricks[3];
  float scale_mm;
  mpu_u32 index_offset; /* into the arena's brick index (entries) */
  mpu_u32 brick_offset; /* added to every brick id of this template (bricks) */
  float band_mm;
  mpu_u32 reserved;
} MpuArenaHeader;

/* The scalar parameters of icp_batch, one kernel argument: IcpSettings in float. */
typedef struct {
  mpu_u32 plane;               /* the length of each probe plane (points, padded) */
  mpu_i32 max_iterations;      /* iterations at most */
  mpu_i32 schedule_iterations; /* no stop on small steps before this many */
  float min_translation;       /* mm: a smaller step (and a smaller turn) stops the loop */
  float min_rotation;          /* rad */
  mpu_u32 min_inliers;         /* fewer inliers: the step is skipped and the loop stops */
  mpu_i32 probe_normal;        /* 1: the probe's normal, 0: the SDF gradient */
  float tolerance_end;         /* mm: the final tolerance of the statistics pass */
  mpu_i32 bins;                /* deviation histogram bins */
  float per_bin;               /* bins per mm */
  mpu_i32 weight_alignment;    /* 1: the normal equations weight each point by its weight plane */
} MpuIcpParams;

/* Terms of the normal equations a work-item accumulates: 21 of J^T J (the upper triangle, row by
 * row) and 6 of J^T r; the host sizes the kernel's __local arrays with it. */
#define MPU_ICP_TERMS 27

/* The output record of one pair: MPU_ICP_RECORD words, then `bins` histogram counts. */
#define MPU_REC_POSE 0 /* 12 words: R row-major, then t (float bits) */
#define MPU_REC_ITERATIONS 12
#define MPU_REC_CONVERGED 13
#define MPU_REC_INLIERS 14
#define MPU_REC_SUM_D2 15  /* sum of squared deviations of the inliers (float bits) */
#define MPU_REC_SUM_ABS 16 /* sum of absolute deviations of the inliers (float bits) */
#define MPU_REC_SUM_W 17   /* sum of the inliers' weights (float bits) */
#define MPU_REC_SUM_WD2 18 /* sum of the inliers' weighted squared deviations (float bits) */
#define MPU_ICP_RECORD 19

#endif
