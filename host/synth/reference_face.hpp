// The reference face of the frame refinement (face/reference_face.hpp): the built-in model's mean
// neutral face, frontal, through the "clean" scanner (no artefacts), put in its canonical frame by
// the HK pipeline that gives the probes and templates theirs (the true landmark triangle where HK
// fails on it), cropped wider than the templates and resampled to 1 mm, with normals.
#pragma once

#include "mpuface/scan.hpp"

namespace mpuface::synth {

Scan build_reference_upper_face();

}  // namespace mpuface::synth
