// Enrollment: a gallery scan becomes a template. Checks that it is a face-sized scan, cleans it
// (spikes, outliers, normals where missing), fits the MPU implicit, finds the landmarks on its
// coarse levels, moves it into the canonical frame and bakes the upper-face crop there. The
// registered scan (the cleaned, cropped points in the template's frame) is kept for the
// baseline matchers.
#pragma once

#include <cstddef>
#include <string>

#include "bake/bake.hpp"
#include "bake/template.hpp"
#include "geometry/preprocess.hpp"
#include "landmarks/crop.hpp"
#include "landmarks/landmarks.hpp"
#include "mpu/mpu_implicit.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

// Face defaults, chosen from the measurements in docs/benchmarks.md (issue 4): with depth 6
// (finest cell ~3.6 mm for a ~230 mm root) and N_min 30 the fit averages the scanner noise
// instead of following it, which keeps the baked field smooth enough for 1.5 mm voxels
// (sampling error vs the MPU surface: RMS 0.015 mm, p99 0.05 mm). Depth 8 / N_min 15 follows
// the noise (RMS 0.067 mm at 1.5 mm) and costs 9x the cells.
inline MpuSettings face_mpu_settings() {
  MpuSettings s;
  s.epsilon_mm = 0.2;
  s.max_level = 6;
  s.n_min = 30;
  return s;
}
inline BakeSettings face_bake_settings() {
  BakeSettings b;
  b.voxel_mm = 1.5f;
  b.band_mm = 4.0f;
  return b;
}

struct EnrollSettings {
  std::size_t min_points = 1000;  // fewer: rejected ("too few points")
  float min_extent_mm = 50.0f;    // the largest bounding-box side of a face scan must lie
  float max_extent_mm = 500.0f;   // between these (catches metres, or a whole body)
  bool remove_spikes = true;
  SpikeSettings spikes;
  bool remove_outliers = true;
  OutlierSettings outliers;
  NormalSettings normals;  // used when the scan has no normals
  MpuSettings mpu = face_mpu_settings();
  BakeSettings bake = face_bake_settings();
  LandmarkSettings landmarks;
  bool allow_fallback = true;  // accept a symmetry-fallback frame (else reject the scan)
  // Register a fallback frame to the mean face so that it follows the HK frame's convention
  // (landmarks/frame_refine.hpp); HK frames are never refined ...
  bool refine_fallback_frame = true;
  // ... but checked against the mean face the same way: one it would turn far (> 20 deg) is a
  // misdetection and gives way to the symmetry fallback (check_and_refine_frame).
  bool check_hk_frame = true;
  CropSettings crop;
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
  LandmarkMethod landmarks = LandmarkMethod::kNone;  // hk or fallback
  std::string landmark_note;                         // why the fallback was used
};

// The checks and cleaning of enrollment, shared with probes: a face-sized scan, spikes and
// outliers removed, normals estimated where missing. Throws Error(kParse) naming `source_name`
// when the scan is not usable.
Scan clean_scan(const Scan& scan, const std::string& source_name, const EnrollSettings& settings);

// Throws Error(kParse) naming `source_name` with the reason when the scan is not usable, and
// Error(kNoFace) when no landmarks are found on it. `source_hash` identifies the source file
// (fnv1a64 of its bytes).
EnrollResult build_template(const Scan& scan, const std::string& source_name,
                            std::uint64_t source_hash, const EnrollSettings& settings = {});

}  // namespace mpuface
