// Automatic nose tip and inner eye corners (Hu & Liu, Sect. 2.2) from the HK types of coarse
// MPU levels, following the recipe of docs/design/mpu-implicits.md, Sect. 3: the nose tip
// is a convex elliptical region of L1 refined on L2, the inner eye corners are concave
// elliptical regions of L2 above it, and the triple must pass geometric checks. When that
// fails, a fallback (nose tip by protrusion, frame by a bilateral-symmetry search) may still
// give a frame; it is reported as such.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "face/curvature.hpp"
#include "face/frame.hpp"
#include "mpu/mpu_implicit.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

struct LandmarkSettings {
  // Octree depth caps. A face's root cube is ~210 mm, so L1 = 3 has ~27 mm cells and L2 = 4
  // ~13 mm cells: coarse enough to smooth noise and pores, fine enough for a nose tip (radius
  // 6-15 mm) and the inner eye corners (docs/benchmarks.md).
  int coarse_level = 3;            // L1: nose-tip regions
  int fine_level = 4;              // L2: nose-tip refinement and eye corners
  int eye_level = -1;              // level the eye pits are taken on (-1: fine_level)
  float sample_spacing_mm = 2.0f;  // seeds projected onto L1/L2: the scan resampled so
  HkThresholds coarse_hk;          // HK thresholds on L1
  HkThresholds fine_hk;            // HK thresholds on L2
  ProjectionSettings projection;
  // Geometric checks (mm).
  float eye_distance_min_mm = 25.0f, eye_distance_max_mm = 50.0f;  // inner-corner distance
  // Typical geometry, to rank the pairs that pass (sfm3448 truth: median 38.8 mm apart, 32.8 mm
  // above the tip in the canonical frame).
  float eye_distance_typical_mm = 38.0f, eye_height_typical_mm = 32.0f;
  float eye_height_min_mm = 15.0f, eye_height_max_mm = 50.0f;  // above the nose tip
  float eye_asymmetry_max_mm = 8.0f;                           // | |nose - right| - |nose - left| |
  float eye_depth_min_mm = 8.0f;  // eye corners lie at least this far behind the nose tip
  float eye_reach_min_mm = 20.0f, eye_reach_max_mm = 75.0f;  // pit search: distance to the tip
  // Scans are taken upright: the face's vertical (the frame's y) lies within this angle of the
  // scan's +y. This is what tells the eyes above the nose from the mouth corners below it.
  float max_tilt_deg = 70.0f;
  float hole_distance_mm = 2.0f;    // a landmark with no input sample this close is rejected
  float min_nose_area_mm2 = 16.0f;  // smaller L1 peak regions are noise
  float nose_refine_mm = 10.0f;     // L2 refinement radius around the L1 peak
  // The frame's x from the upper face's symmetry plane through the tip rather than from the
  // eye-corner line alone (y, z follow); the corners stay where they were found.
  bool symmetry_frame = true;
  float nose_centroid_mm = 0.0f;  // >0: then the K-weighted peak centre within this
  bool dense_tip = true;          // re-take the tip among the scan's own points near it
  float nose_midline_mm = 8.0f;   // final tip: within this of the midline between the eyes
  // Where the inner eye corner lies relative to the centre of its pit region, in the canonical
  // frame (x outwards from the midline, y up, z out of the face), mm. Calibrated on sfm3448
  // scans of another seed than the evaluation's (docs/benchmarks.md); zero disables.
  Eigen::Vector3f eye_offset_mm{2.9f, -1.35f, -0.6f};
  float nose_protrusion_gap_mm = 12.0f;  // candidates this far behind the top peak are dropped
  float eye_snap_mm = 4.0f;              // an eye pit's centre may move this far to rest on data
  int nose_candidates = 4;               // peak regions tried as the nose tip, best first
  bool fallback = true;                  // try the symmetry fallback when HK detection fails
  float fallback_min_protrusion_mm = 10.0f;  // the tip over the ring 25-40 mm around it
  float fallback_max_asymmetry_mm = 2.5f;    // RMS mirror distance of the best plane
  FrameSettings frame;
};

// kReference: no landmark detector found the frame; the mean face registered to the scan did
// (locate_face.hpp), and the landmarks are the mean face's.
enum class LandmarkMethod { kNone, kHk, kFallback, kReference };
const char* landmark_method_name(LandmarkMethod m);  // "none", "hk", "fallback", "reference"

struct DetectedLandmark {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // input (scan) frame, mm
  double confidence = 0;                               // 0..1; 0 = not found
  bool found = false;
};

struct LandmarkResult {
  LandmarkMethod method = LandmarkMethod::kNone;
  DetectedLandmark nose_tip, right_eye_inner, left_eye_inner;
  double confidence = 0;  // of the whole triple, 0..1
  std::string reason;     // why no landmarks (method none) or why the fallback was used
  Eigen::Isometry3d to_canonical = Eigen::Isometry3d::Identity();  // valid unless method none
  double ms = 0;  // wall time of the detection (and of the coarse fit for locate_landmarks)
  // What the detector looked at, for `render --curvature` and debugging.
  std::vector<SurfaceSample> coarse_samples, fine_samples;

  bool ok() const { return method != LandmarkMethod::kNone; }
  FaceTriangle triangle() const {
    return {nose_tip.position, right_eye_inner.position, left_eye_inner.position};
  }
};

// On an MPU fitted to the cleaned scan (enrollment's full fit; only levels <= fine_level are
// used). `clean` holds the points the fit used (for the filled-hole check).
LandmarkResult detect_landmarks(const MpuImplicit& mpu, const Scan& clean,
                                const LandmarkSettings& s = {});

// Probes: fits only the coarse levels (max_level = fine_level) and detects. `mpu` gives the
// remaining fit settings (epsilon, N_min, ...).
LandmarkResult locate_landmarks(const Scan& clean, const MpuSettings& mpu,
                                const LandmarkSettings& s = {});

}  // namespace mpuface
