// A probe as matching takes it (Hu & Liu Sect. 2.3): the scan cleaned like a gallery scan,
// registered into the canonical frame by its own landmarks (coarse MPU levels only), cut to the
// expression-stable upper face and resampled to a uniform spacing, so that every probe has a
// few thousand evenly spread points whatever its scanner's density.
#pragma once

#include <string>

#include <Eigen/Geometry>

#include "enroll/enroll.hpp"
#include "landmarks/crop.hpp"
#include "landmarks/landmarks.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

struct ProbeSettings {
  EnrollSettings clean;         // the same checks and cleaning as enrollment (and its MPU settings)
  CropSettings crop;            // the same upper-face crop as the templates
  bool upper_face_only = true;  // false: the whole canonical face (kdtree-classic, issue 7)
  float spacing_mm = 2.0f;      // uniform resampling of the crop (0 keeps every point)
  bool allow_fallback = true;   // accept a symmetry-fallback frame (else Error)
};

struct PreparedProbe {
  Scan scan;  // canonical frame, upper face, resampled; points with normals
  LandmarkResult landmarks;
  Eigen::Isometry3d to_canonical = Eigen::Isometry3d::Identity();  // input scan -> canonical
  double ms = 0;  // wall time of the whole preparation
};

// Throws Error(kParse) naming `source_name` when the scan is unusable or the crop leaves fewer
// than 100 points, Error(kNoFace) when it has no landmarks (with the detector's reason).
PreparedProbe prepare_probe(const Scan& raw, const std::string& source_name,
                            const ProbeSettings& settings = {});

}  // namespace mpuface
