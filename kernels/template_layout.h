/* Layout of a baked template, shared by the C++ host (gallery/bake) and the OpenCL kernels, so
 * that both index voxels the same way. Plain C preprocessor only: valid C++ and OpenCL C 1.2.
 * A test checks that the host's sampler and the kernels agree on these numbers. */
#ifndef MPU_TEMPLATE_LAYOUT_H
#define MPU_TEMPLATE_LAYOUT_H

/* Bricks of 4 x 4 x 4 grid samples; voxel (x, y, z) of a brick is at x + 4 * (y + 4 * z). A
 * 4 mm band around a face is 5-6 voxels thick at 1.5-2 mm, so 8^3 bricks were mostly dead
 * volume: 4^3 bricks hold the same valid voxels in about a third of the bytes. */
#define MPU_BRICK_LOG2 2
#define MPU_BRICK_DIM 4
#define MPU_BRICK_VOXELS 64
/* Entry of the dense brick index for a brick that holds no surface. */
#define MPU_EMPTY_BRICK (-1)
/* Signed distance codes: int8, value_mm = code * scale_mm, |code| <= MPU_CODE_MAX. */
#define MPU_CODE_MAX 127
/* The code of an invalid voxel (no input sample near it, or outside the implicit's support):
 * validity is folded into the codes, no separate mask. */
#define MPU_CODE_INVALID (-128)

#endif
