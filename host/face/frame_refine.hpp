// Symmetry-fallback frames brought into the HK frame's convention. The two frames are
// defined differently (the fallback's vertical is the face's PCA axis, the HK frame's the
// landmark triangle turned by a fixed tilt), so a template enrolled with one and a probe
// registered with the other start several degrees and millimetres apart: outside the adaptive
// matcher's basin (the SDF band is 4 mm), and a genuine pair scores like an impostor.
//
// The fix follows Salah, Alyuz & Akarun ("Registration of three-dimensional face scans with
// average face models", J. Electronic Imaging 17(1), 2008): register the scan to an average
// face. Here the average face is the built-in model's mean face, captured frontally and put in
// its canonical frame by the same HK pipeline, so that the frame the scan inherits from it is an
// HK-convention frame. Only fallback frames are refined; HK frames are left as they are, except
// that the same registration checks them: an HK frame that the mean face would turn far is a
// misdetection (on the built-in model, the HK triple taken 40-80 deg off the face), and the
// symmetry fallback's frame replaces it.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "face/crop.hpp"
#include "face/face_settings.hpp"
#include "face/landmarks.hpp"
#include "mpuface/scan.hpp"
#include "registration/icp.hpp"

namespace mpuface {

// The ICP's tolerance schedule starts wider than the matchers' (10 mm): on pitched captures the
// fallback frame was measured 7-20 degrees off (its vertical is the face's PCA axis), i.e. up to
// ~15 mm at the brows 50 mm from the nose tip; nearest-neighbour correspondences keep a wide
// basin (a frame turned 22 degrees and moved 6 mm comes back within 1 degree).
inline IcpSettings frame_refine_icp_settings() {
  IcpSettings s;
  s.tolerance_start_mm = 16.0;
  s.tolerance_end_mm = 2.0;
  s.schedule_iterations = 12;
  s.max_iterations = 40;
  s.weighting = {false, false};  // every point of the crop counts alike against the mean face
  return s;
}

struct FrameRefineSettings {
  CropSettings crop;        // the part of the scan registered: the templates' upper face
  float spacing_mm = 2.0f;  // the crop resampled to this (mm) before the ICP
  int passes = 2;           // re-crop in the refined frame and register again (crop edges)
  IcpSettings icp = frame_refine_icp_settings();
  // > 0: the refined origin is re-taken as the scan's nose tip within this of the ICP's origin
  // (mm); 0 keeps the ICP's origin (the mean face's tip).
  float anchor_radius_mm = 10.0f;
  // The correction is kept only when the final ICP found the reference for at least this share
  // of the scan's crop points within tolerance_end_mm (measured: built-in identities 0.75-1.0,
  // sfm3448 faces, less like the built-in mean, 0.44-0.74; a flat plate 0.44) ...
  double min_inlier_fraction = 0.5;
  // ... and when it turns and moves the frame by no more than these (a larger correction means
  // the ICP slid off, not that the fallback was that wrong; the plate: 43 deg, 54 mm).
  double max_rotation_deg = 30.0;
  double max_translation_mm = 25.0;
  // A correction of any size is kept when the final ICP fits this share of the crop or more: a
  // frame found by the global search (locate_face.hpp) may start further off than a fallback
  // frame, and a fit this good is no slide (the plate: 0.44; correct faces 0.44-1.0).
  double trust_inlier_fraction = 0.7;
  // An HK frame is rejected (check_hk_frame) when its registration to the mean face turns it by
  // more than this (deg), whatever the inliers. Measured corrections (seed 3, both gavabdb
  // presets): correct HK frames 0.7-10.3 deg (64 built-in scans), <= 13.4 deg (24 sfm3448
  // scans); misdetections, HK frames 39-136 deg off the true landmarks' frame, 26.3-70.5 deg
  // (14 built-in scans; 26.3 where the ICP found only 6 % inliers); one frame 21 deg off, 25.0.
  // 20 deg lies mid-gap, >= 6 deg from both sides; 25-30 would keep the 25.0 and 26.3 cases.
  double hk_max_rotation_deg = 20.0;
  // Where the face was located, an HK frame over that limit still stays unless the best other
  // frame fits the mean face (fit_mean_face) better by more than this share: on sfm3448 faces
  // unlike the mean face, right HK frames measured 22-37 deg from it and the mean face's
  // registrations slid 15-40 mm along them, fitting 0.04-0.12 better than the HK frames.
  double hk_keep_margin = 0.15;
};

struct FrameRefinement {
  Eigen::Isometry3d to_canonical = Eigen::Isometry3d::Identity();  // refined, or the input one
  bool accepted = false;                        // false: the input frame is returned unchanged
  double inlier_fraction = 0;                   // of the final ICP pass
  double rms_mm = 0;                            // sqrt of its inlier mean squared distance
  double rotation_deg = 0, translation_mm = 0;  // size of the correction (at the origin)
  std::string note;                             // what was done, or why the correction was rejected
};

// The reference: the built-in model's mean face in the HK canonical frame, cropped (generously)
// to the upper face, with normals (reference_face.hpp). Parsed from the embedded asset on first
// use, thread-safe, then shared.
const Scan& reference_upper_face();

// Registers `clean` (the cleaned scan, input frame, with normals) in the frame `to_canonical`
// to the reference by rigid point-to-plane ICP (run_icp with kd-tree correspondences) and
// returns correction * to_canonical, or the input frame when the ICP is poor (see the settings).
FrameRefinement refine_frame_to_reference(const Scan& clean, const Eigen::Isometry3d& to_canonical,
                                          const FrameRefineSettings& s = {});

// For enrollment and probes: when `lm` is a symmetry-fallback result, refines its frame (and
// moves the placeholder eye corners with it) and appends what happened to lm.reason. HK results
// and failures are left untouched. Returns true when the frame changed.
bool refine_fallback_landmarks(LandmarkResult& lm, const Scan& clean,
                               const FrameRefineSettings& s = {});

// What enrollment and probes run on their landmarks, the same on both sides: with
// settings.check_hk_frame, an HK result whose frame the mean face turns by more than
// s.hk_max_rotation_deg is replaced by the symmetry fallback on the same samples (method
// kFallback, lm.reason "HK frame rejected: NN deg from the mean face ..."; when the fallback is
// off or fails too, the HK result stays, with that noted in lm.reason). Then, with
// settings.refine_fallback_frame, a fallback frame is refined (refine_fallback_landmarks). A kept
// HK result is not changed. Failures (method none) are left alone.
void check_and_refine_frame(LandmarkResult& lm, const Scan& clean, const FaceSettings& settings,
                            const FrameRefineSettings& s = {});

// The same decision where the face was located (locate_face.hpp). An HK result is kept when the
// mean face turns it by no more than s.hk_max_rotation_deg, or when the mean face fits the scan
// from it (fit_mean_face) within s.hk_keep_margin of the best other frame, or when the mean
// face's refinement could not confirm that frame (too few inliers). The other frames: the
// located one (method kReference; the eye corners are the mean face's, found = false) and the
// symmetry fallback's, each refined against the mean face; the better fit wins. A scan the
// detector found nothing on takes the better of the two.
// Returns the frame that lost where the two disagreed (an HK frame over the rotation limit, kept
// or replaced): the runner-up, which matching may try beside the winner.
std::optional<Eigen::Isometry3d> confirm_or_replace_frame(
    LandmarkResult& lm, const FaceLocation& location, const ScanQuality& quality, const Scan& clean,
    const FaceSettings& settings, const FrameRefineSettings& s = {});

// A located frame (scan -> mean face, e.g. one of FaceLocation::alternatives) refined against
// the mean face as confirm_or_replace_frame refines the chosen one; unchanged when the
// refinement is not accepted.
Eigen::Isometry3d refine_located_frame(const Scan& clean, const Eigen::Isometry3d& to_canonical,
                                       const FaceSettings& settings,
                                       const FrameRefineSettings& s = {});

}  // namespace mpuface
