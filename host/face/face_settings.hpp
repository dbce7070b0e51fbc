// What turns a raw scan into a face in the canonical frame, for gallery scans and probes alike:
// the checks, the cleaning, the MPU fit (Ohtake et al. 2003) the landmarks are found on, the
// landmark detector, the frame checks and the upper-face crop (prepare_face.hpp).
#pragma once

#include <cstddef>

#include "face/crop.hpp"
#include "face/landmarks.hpp"
#include "face/locate_face.hpp"
#include "face/scan_quality.hpp"
#include "geometry/preprocess.hpp"
#include "mpu/mpu_implicit.hpp"

namespace mpuface {

// Face defaults, chosen from the measurements in docs/benchmarks.md: with depth 6 (finest cell
// ~3.6 mm for a ~230 mm root) and N_min 30 the fit averages the scanner noise instead of
// following it, which keeps the baked field smooth enough for 1.5 mm voxels (sampling error vs
// the MPU surface: RMS 0.015 mm, p99 0.05 mm). Depth 8 / N_min 15 follows the noise (RMS
// 0.067 mm at 1.5 mm) and costs 9x the cells.
inline MpuSettings face_mpu_settings() {
  MpuSettings s;
  s.epsilon_mm = 0.2;
  s.max_level = 6;
  s.n_min = 30;
  return s;
}

struct FaceSettings {
  std::size_t min_points = 1000;  // fewer: rejected ("too few points")
  float min_extent_mm = 50.0f;    // the largest bounding-box side of a face scan must lie
  float max_extent_mm = 3000.0f;  // between these (catches metres, or a room)
  // Follow the measured spacing, depth step and noise of each scan (adapt_face_settings, which
  // returns settings with this off: they are the scan's own, and adapting them again keeps them).
  bool adapt_to_scan = true;
  // Find the face first (locate_face.hpp): cut the scan to the face's region, and give a frame
  // where the landmark detector finds none.
  LocateFaceSettings locate;
  bool remove_spikes = true;
  SpikeSettings spikes;
  bool remove_outliers = true;
  OutlierSettings outliers;
  NormalSettings normals;  // used when the scan has no normals
  // Depth cameras: the points moved onto local planes (MLS projection) after the cleaning, then
  // normals re-estimated where the scan had none. adapt_face_settings turns it on for scans
  // rougher than smooth_above_noise_mm.
  bool smooth = false;
  SmoothSettings smoothing;
  float smooth_above_noise_mm = 0.5f;
  MpuSettings mpu = face_mpu_settings();
  LandmarkSettings landmarks;
  bool allow_fallback = true;  // accept a symmetry-fallback frame (else refuse the scan)
  // Register a fallback frame to the mean face so that it follows the HK frame's convention
  // (face/frame_refine.hpp); HK frames are never refined ...
  bool refine_fallback_frame = true;
  // ... but checked against the mean face the same way: one it would turn far (> 20 deg) is a
  // misdetection and gives way to the symmetry fallback (check_and_refine_frame).
  bool check_hk_frame = true;
  CropSettings crop;
  // The frame refinement's final ICP tolerance (mm) is at least this: noise and depth steps
  // raise it (adapt_face_settings), or a noisy scan's refinement would find too few inliers.
  double frame_tolerance_mm = 2.0;
  // Fewer points than this in the part that is matched (the crop, after any resampling):
  // refused, for templates and probes alike.
  std::size_t min_crop_points = 100;
};

// The settings with every sensor-dependent threshold raised to what the measured spacing,
// depth step and noise need (scan_quality.cpp); thresholds are never lowered below the given
// ones, so a clean laser scan keeps the defaults.
FaceSettings adapt_face_settings(const FaceSettings& settings, const ScanQuality& quality);

}  // namespace mpuface
