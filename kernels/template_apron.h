/* The device-side brick layout the ICP kernel samples (built on the host from the template
 * arena by host/match/adaptive_ocl_apron.cpp): every allocated 4^3 brick is stored with a +1
 * apron, 5^3 codes copied from the brick and its +x, +y, +z neighbours, so that the 8 corners of
 * every cell lie in one brick (one index lookup, fixed offsets) where the plain layout needs up
 * to 8 lookups for the 58% of cells that touch a brick's far faces. An invalid voxel (an invalid
 * code, an empty neighbour, beyond the grid) holds MPU_APRON_INVALID, the baked templates' own
 * invalid code. Plain C preprocessor only: valid C++ and OpenCL C 1.2. */
#ifndef MPU_TEMPLATE_APRON_H
#define MPU_TEMPLATE_APRON_H

#include "template_layout.h"

#define MPU_APRON_DIM 5
/* Voxel (x, y, z) of an aproned brick is at x + 5 * (y + 5 * z). */
#define MPU_APRON_ROW 5
#define MPU_APRON_SLICE 25
/* Bytes per aproned brick: 125 codes padded to a multiple of 16. */
#define MPU_APRON_STRIDE 128
#define MPU_APRON_INVALID MPU_CODE_INVALID

#endif
