// How far a result can be trusted: the scan as its sensor gave it (measured on the scan itself),
// whether the face was found without landmarks, and how the face frame was found. The Engine
// returns one with every enrollment, identification and verification (of the scan it prepared);
// the gallery keeps the enrolled scan's with its template; the CLI and the service write it as
// "quality" with these field names (docs/json.md).
#pragma once

#include <cstddef>
#include <string>

namespace mpuface {

// The rule for AcquisitionQuality::weak: a scan is weak when its face frame did not come from the
// HK landmark detector (the symmetry search or the mean face's registration gave it), or when it
// is rougher than kWeakNoiseMm (RMS distance to the local plane). A weak result is an answer, not
// an error, but a less reliable one: a caller may ask for another capture.
//
// Measured on the built-in face (`mpuface synth --seed 11`, frontal1 enrolled, the other captures
// identified with kdtree, gallery and probes of one preset; 151 probes): gavabdb (noise_mm
// 0.10-0.12) scores its genuine pairs 0.82-0.98; kinect (0.77-1.39) 0.69-0.88, 5 of 40 below the
// verify threshold (0.75); kinect with noise_sigma_mm 1.6-4 (measured 1.06-1.82) every genuine
// pair below it, and at 4 mm 3 of 18 probes miss rank 1. Of the 55 probes at or below 1.0 mm, 54
// score >= 0.75 and all rank right; of the 96 above it, 76 score below 0.75, the three misses
// among them. The HK probes at or below 1.0 mm ranked right whatever their landmark confidence
// (0.00-0.50, 13 of 43 below 0.05): the confidence is reported, not in the rule. The 32 probes
// with a fallback or reference frame all ranked right too; they are weak by policy, as their
// frame comes from a search against the mean face, not from the face's own landmarks.
inline constexpr double kWeakNoiseMm = 1.0;

struct AcquisitionQuality {
  std::string landmark_method = "none";  // "hk", "fallback" (symmetry), "reference" (mean face)
  double landmark_confidence = 0;        // of the landmark triple, 0..1
  bool fallback_used = false;            // landmark_method is "fallback" or "reference"
  bool face_located = false;             // the landmark-free search found the face
  double location_confidence = 0;        // of that search, 0..1 (0 when not found)
  double spacing_mm = 0;                 // median distance to the nearest other point
  double depth_step_mm = 0;              // median step between distinct depths; 0 = none
  double noise_mm = 0;                   // RMS distance to the local plane of 12 neighbours
  std::size_t points = 0;                // of the scan as given
  bool weak = true;                      // weak_acquisition() of the fields above
};

// The rule above.
inline bool weak_acquisition(const AcquisitionQuality& q) {
  return q.landmark_method != "hk" || q.noise_mm > kWeakNoiseMm;
}

}  // namespace mpuface
