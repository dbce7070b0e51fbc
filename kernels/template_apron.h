/* The device-side brick layout the ICP kernel samples (built on the host from the template
 * arena by host/match/adaptive_ocl_apron.cpp): every allocated 8^3 brick is stored with a +1
 * apron, 9^3 codes copied from the brick and its +x, +y, +z neighbours, so that the 8 corners of
 * every cell lie in one brick (one index lookup, fixed offsets) where the 8^3 layout needs up to
 * 8 lookups for the 33% of cells that touch a brick's far faces. An invalid voxel (validity bit
 * clear, an empty neighbour, beyond the grid) holds the code MPU_APRON_INVALID, which baked
 * codes never take (|code| <= MPU_CODE_MAX), so validity needs no separate mask. Plain C
 * preprocessor only: valid C++ and OpenCL C 1.2. */
#ifndef MPU_TEMPLATE_APRON_H
#define MPU_TEMPLATE_APRON_H

#define MPU_APRON_DIM 9
/* Voxel (x, y, z) of an aproned brick is at x + 9 * (y + 9 * z). */
#define MPU_APRON_ROW 9
#define MPU_APRON_SLICE 81
/* Bytes per aproned brick: 729 codes padded to a multiple of 16. */
#define MPU_APRON_STRIDE 736
#define MPU_APRON_INVALID (-128)

#endif
