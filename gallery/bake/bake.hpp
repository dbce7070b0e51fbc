// Baking an implicit into a TemplateGrid, and the C++ sampler that is the oracle for the
// OpenCL sampler of the matcher.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "bake/template.hpp"
#include "mpu/implicit.hpp"

namespace mpuface {

struct BakeSettings {
  float voxel_mm = 1.0f;  // grid spacing h (mm)
  float band_mm = 4.0f;   // truncation band tau (mm); bricks within tau + 1 brick of f = 0
  float validity_radius_mm = 2.5f;  // a voxel is valid when an input sample lies this close
  int newton_steps = 3;             // projection of a grid point onto f = 0 for the distance
  float margin_mm = 6.0f;           // box around the samples
  // Clear the valid voxels that no valid sample reads and drop the bricks left empty: every
  // sample stays the same, the template gets smaller. Off only for the tests that check that.
  bool prune = true;
};

// Samples f on the grid around `samples` (the enrolled points, which also set validity).
TemplateGrid bake(const Implicit& f, const std::vector<Eigen::Vector3f>& samples,
                  const BakeSettings& settings = {});

struct TemplateSample {
  float value = 0;                                     // signed distance, mm (truncated)
  Eigen::Vector3f gradient = Eigen::Vector3f::Zero();  // analytic gradient of the trilinear
                                                       // interpolant, mm/mm
  bool valid = false;  // all 8 corners allocated and valid (else: outside the band, or a hole)
};

// Trilinear value and analytic gradient from the 8 surrounding grid samples.
TemplateSample sample(const TemplateGrid& grid, const Eigen::Vector3f& p);

}  // namespace mpuface
