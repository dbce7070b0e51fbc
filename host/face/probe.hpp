// A probe as matching takes it (Hu & Liu Sect. 2.3): prepared like a gallery scan (prepare_face,
// coarse MPU levels only), in the canonical frame, cut to the expression-stable upper face and
// resampled to a uniform spacing, so that every probe has a few thousand evenly spread points
// whatever its scanner's density.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "face/face_settings.hpp"
#include "face/landmarks.hpp"
#include "face/locate_face.hpp"
#include "face/prepare_face.hpp"
#include "face/scan_quality.hpp"
#include "mpuface/quality.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

struct ProbeSettings {
  FaceSettings face;            // the same checks, cleaning, landmarks and crop as enrollment
  bool upper_face_only = true;  // false: the whole canonical face (kdtree-classic)
  float spacing_mm = 2.0f;      // uniform resampling of the crop (0 keeps every point)
  // Other frames prepared where the frame is uncertain (prepare_face.hpp's FrameAlternative):
  // matching tries each and every template keeps the best (identify.hpp). 0: none.
  std::size_t max_alternatives = 2;
};

struct PreparedProbe {
  Scan scan;                 // canonical frame, upper face, resampled; points with normals
  LandmarkResult landmarks;  // its method and confidence say how the frame was found
  Eigen::Isometry3d to_canonical = Eigen::Isometry3d::Identity();  // input scan -> canonical
  ScanQuality quality;                                             // of the raw scan (prepare_face)
  FaceLocation location;  // the landmark-free search (found = false when off)
  // The probe in other frames (crop = scan in that frame), most often none.
  std::vector<FrameAlternative> alternatives;
  double ms = 0;  // wall time of the whole preparation

  // scan, then every alternative's: the frames matching tries.
  std::vector<const Scan*> frames() const;
};

// The public quality record of a prepared scan (mpuface/quality.hpp), weak by its rule.
AcquisitionQuality acquisition_quality(const ScanQuality& quality, const FaceLocation& location,
                                       const LandmarkResult& landmarks);
inline AcquisitionQuality acquisition_quality(const PreparedProbe& p) {
  return acquisition_quality(p.quality, p.location, p.landmarks);
}

// prepare_face with FaceFit::kCoarse and the settings' crop and spacing; its errors.
PreparedProbe prepare_probe(const Scan& raw, const std::string& source_name,
                            const ProbeSettings& settings = {});

}  // namespace mpuface
