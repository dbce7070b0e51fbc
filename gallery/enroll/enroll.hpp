// Enrollment: a gallery scan becomes a template. prepare_face (the probes' preparation, with the
// full MPU fit) checks, cleans, finds the landmarks on the fit's coarse levels and crops the upper
// face in the canonical frame; the fit, moved into that frame, is baked over the crop. The
// registered scan (the cleaned, cropped points in the template's frame) is kept for the
// baseline matchers.
#pragma once

#include <cstddef>
#include <string>

#include "bake/bake.hpp"
#include "bake/template.hpp"
#include "face/face_settings.hpp"
#include "face/landmarks.hpp"
#include "face/prepare_face.hpp"
#include "mpuface/quality.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

// The template grid for faces: 1.5 mm voxels in a 4 mm narrow band (docs/benchmarks.md).
inline BakeSettings face_bake_settings() {
  BakeSettings b;
  b.voxel_mm = 1.5f;
  b.band_mm = 4.0f;
  return b;
}

// The face preparation (shared with the probes) and the template grid.
struct EnrollSettings : FaceSettings {
  BakeSettings bake = face_bake_settings();
};

struct EnrollTimings {
  double preprocess_ms = 0, fit_ms = 0, landmarks_ms = 0, bake_ms = 0;
};

struct EnrollResult {
  Template tmpl;
  Scan registered;  // cleaned points with normals (and triangles), in the template's frame
  EnrollTimings timings;
  std::size_t removed_points = 0;
  MpuStats mpu;
  LandmarkMethod landmarks = LandmarkMethod::kNone;  // hk, fallback or reference
  std::string landmark_note;                         // why the fallback was used
  AcquisitionQuality quality;  // of the gallery scan, stored with the template
};

// Throws Error(kParse) naming `source_name` with the reason when the scan is not usable, and
// Error(kNoFace) when no landmarks are found on it. `source_hash` identifies the source file
// (fnv1a64 of its bytes).
EnrollResult build_template(const Scan& scan, const std::string& source_name,
                            std::uint64_t source_hash, const EnrollSettings& settings = {});

}  // namespace mpuface
