// One face preparation for enrollment and probes (Hu & Liu Sect. 2.2-2.3): the scan's sensor is
// measured (spacing, depth steps, noise) and the thresholds follow it, the face is located and
// cut out of whatever else the capture shows (locate_face.hpp), it is cleaned (spikes, outliers,
// normals where missing), its landmarks are found on coarse MPU levels, the frame they give is
// checked against the mean face (frame_refine.hpp), and the scan is moved into the canonical frame
// and cut to the expression-stable upper face.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "face/face_settings.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

// Which MPU fit the landmarks are found on: kCoarse fits only the coarse levels the detector
// reads (locate_landmarks: probes); kFull fits every level and keeps the fit, which enrollment
// bakes (detect_landmarks on the same fit).
enum class FaceFit { kCoarse, kFull };

struct PrepareFaceOptions {
  FaceFit fit = FaceFit::kCoarse;
  bool upper_face_only = true;  // false: the whole face in the canonical frame (kdtree-classic)
  float spacing_mm = 0.0f;      // > 0: the crop resampled uniformly to this spacing (mm)
  // At most this many other frames (PreparedFace::alternatives) where the frame is uncertain;
  // 0 prepares none (enrollment).
  std::size_t max_alternatives = 0;
};

// The scan in another frame than the chosen one, for matching to try beside it: the frame that
// lost the choice between the HK landmarks and the mean face ("runner-up"), or the mean face
// registered at another place of the scan whose nose stands out more ("another place").
struct FrameAlternative {
  Eigen::Isometry3d to_canonical = Eigen::Isometry3d::Identity();  // input -> canonical
  Scan crop;           // as PreparedFace::crop, in this frame
  std::string origin;  // "runner-up" or "another place"
};

struct PreparedFace {
  Scan clean;                        // cleaned, with normals, in the input frame
  std::unique_ptr<MpuImplicit> mpu;  // FaceFit::kFull only: the fit, input frame
  LandmarkResult landmarks;
  Eigen::Isometry3d to_canonical = Eigen::Isometry3d::Identity();  // input -> canonical
  Scan crop;                                   // canonical frame: upper face (or whole), resampled
  std::size_t removed_points = 0;              // by the cleaning
  ScanQuality quality;                         // of the raw scan
  FaceLocation location;                       // the landmark-free search (found = false when off)
  std::size_t region_points = 0;               // of the raw scan inside the face's region
  std::vector<FrameAlternative> alternatives;  // PrepareFaceOptions::max_alternatives
  double locate_ms = 0, clean_ms = 0, fit_ms = 0, landmarks_ms = 0, crop_ms = 0;
  double alternatives_ms = 0;
};

// The checks and cleaning alone: a face-sized scan, spikes and outliers removed, normals
// estimated where missing. Throws Error(kParse) naming `source_name` when it is not usable.
Scan clean_scan(const Scan& scan, const std::string& source_name, const FaceSettings& settings);

// Throws Error(kParse) naming `source_name` when the scan is not usable or the crop keeps fewer
// than settings.min_crop_points, Error(kNoFace) when it has no landmarks (with the detector's
// reason) or only a fallback frame that settings.allow_fallback refuses.
PreparedFace prepare_face(const Scan& raw, const std::string& source_name,
                          const FaceSettings& settings, const PrepareFaceOptions& options = {});

}  // namespace mpuface
