// The zero set of a baked template as a triangle mesh (surface nets on the brick grid), to look
// at what an enrolled face has become: `mpuface gallery export`.
#pragma once

#include "bake/template.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

// One vertex for each grid cell whose 8 corners are valid and change sign (at the mean of the
// edge crossings), two triangles for each sign-changing edge shared by 4 such cells; normals
// from the sampler's gradient. Holes the MPU filled are holes here: a template keeps only the
// voxels an input sample supports.
Scan template_mesh(const TemplateGrid& grid);

}  // namespace mpuface
